"""The deformation space: per-face rotations and stretches, C1 in time, back to vertices.

Kendall's space quotients only the global similarity: limbs of an articulated motion still blend
like vertex positions. Here each face f of keyframe j carries its deformation gradient from a
reference mesh X0,

    D_jf = B(X_j)_f B(X0)_f^{-1},      B(X)_f = [v2 - v1, v3 - v1, n / sqrt(|n|)]

(n the unnormalised normal; Sumner & Popović's scaling keeps B invertible and scale-consistent),
split by the polar decomposition D = R S into a rotation R ∈ SO(3) and a stretch S ∈ SPD(3).
The C1 curves of the R's and S's through the keyframes run on the power manifolds SO(3)^F and
SPD(3)^F (all faces at once; the stretches with the flat metric) with the morph's method. A
frame is the mesh whose gradients best match D(t) applied to the reference's, in the
area-weighted least-squares sense,

    min_x  sum_f a_f || grad_f x - D_f(t) grad_f X0 ||^2,

one sparse Poisson system (G^T A G) x = G^T A g(t) with libigl's gradient operator G, factorised
once (scipy's SuperLU); all frames asked for at once are one multi-right-hand-side solve. The
stretches carry scale (a keyframe scaled by s has S = s I), so the frames have their own size:
a bending limb keeps its length instead of shrinking with a size curve.

The system fixes the mesh only up to a translation per connected component: one vertex per
component is pinned and each component is then moved so that its mean follows a C1 curve
through the keyframes' component means (a vertex no face uses is a component of its own).

References
----------
R. W. Sumner, J. Popović, *Deformation transfer for triangle meshes*, SIGGRAPH 2004.
M. Alexa, D. Cohen-Or, D. Levin, *As-rigid-as-possible shape interpolation*, SIGGRAPH 2000.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from functools import cached_property

import numpy as np

from ..curves import BernsteinCurve, PiecewiseBezier, QuaternionCurve, bernstein
from ..errors import DeformationSpaceError
from ..manifolds import SO3, SPD, Euclidean, Power
from ..manifolds.so3 import matrix_to_rotvec
from ..manifolds.spd import positive_definite

__all__ = ["DeformationField", "FaceBasis", "face_polar",
           "HALF_TURN_LIMIT", "MAX_DROPPED_AREA"]

#: A per-face rotation between consecutive keyframes closer than this (radians) to a half-turn
#: has no clear turning direction: neighbouring faces could turn opposite ways and tear the mesh.
HALF_TURN_LIMIT = np.pi - 0.1
#: Frames whose per-face curves are evaluated together (the solve takes all frames at once).
CURVE_CHUNK = 8
#: Faces that cannot be followed (inside out, nearly a half-turn) are left to their neighbours
#: while they cover at most this fraction of the surface; beyond it, the morph is refused.
MAX_DROPPED_AREA = 0.01
#: A face whose area in a keyframe is at most this share of its area in the reference has
#: collapsed there: its orientation is rounding noise (left out of the solve).
DEGENERATE_AREA = 1e-6


def _keep_positive(curve: PiecewiseBezier, tol: float = 1e-12) -> PiecewiseBezier:
    """The curve with the velocity at each knot shrunk (halved, as often as needed, per face)
    until every control point is positive definite, so that the whole curve is (each point
    is a convex combination of its segment's control points).

    Shrinking w_i on both sides of knot i keeps the curve C1; it changes nothing where the
    control points were already positive definite.
    """
    points = curve.points
    n = len(points)
    # which knot each inner control point hangs on: (segment, index in segment, knot)
    hangs = []
    for s, seg in enumerate(curve.segments):
        if len(seg) == 4:
            hangs += [(s, 1, s), (s, 2, (s + 1) % n)]
        elif len(seg) == 3:  # the 2014 method's quadratic end segments
            hangs.append((s, 1, s + 1 if s == 0 else s))
    if not hangs:
        return curve
    # Usually every control point is positive definite already: checked in place, each
    # against its knot's size.
    margin = tol * np.abs(points.reshape(n, -1, 9)).max(axis=-1)  # (knots, faces)
    if all(positive_definite(curve.segments[s][c], margin[k]).all() for s, c, k in hangs):
        return curve
    scale = np.ones(points.shape[:2])  # (knots, faces)
    segments = [seg.copy() for seg in curve.segments]
    for attempt in range(12):
        bad = np.zeros_like(scale, dtype=bool)
        for s, c, k in hangs:
            p = points[k]
            b = p + scale[k][:, None, None] * (curve.segments[s][c] - p)
            segments[s][c] = b
            bad[k] |= ~positive_definite(b, margin[k])
        if not bad.any():
            break
        scale[bad] = 0.0 if attempt == 10 else scale[bad] / 2
    return PiecewiseBezier(curve.manifold, curve.times, segments, closed=curve.closed,
                           method=curve.method)


class FaceBasis:
    """Each face's orthonormal frame Q = [t1, t2, n̂] (t1 along e1 = v2 - v1, t2 = n̂ × t1)
    and B(X) in it: B = Q diag(P, sqrt|n|), P = [[a, b], [0, c]] upper triangular with
    a = |e1|, b = e2·t1, c = |n| / |e1| (n = e1 × e2). Scalars of shape (..., F), vectors as
    three such arrays (x, y, z: whole-array arithmetic without strided 3-vectors); degenerate
    faces get finite values (their frames are meaningless)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        xyz = [np.ascontiguousarray(vertices[..., c]) for c in range(3)]
        v1 = [x[..., faces[:, 0]] for x in xyz]
        e1 = [x[..., faces[:, 1]] - o for x, o in zip(xyz, v1, strict=True)]
        e2 = [x[..., faces[:, 2]] - o for x, o in zip(xyz, v1, strict=True)]
        n = _cross(e1, e2)
        self.a = np.sqrt(_dot(e1, e1))
        self.norm = np.sqrt(_dot(n, n))
        self.area = self.norm / 2
        self.scale = max(float(np.abs(c).max(initial=0.0)) for c in e1) or 1.0
        a_safe = np.where(self.a > 0, self.a, 1.0)
        self.t1 = [c / a_safe for c in e1]
        norm_safe = np.where(self.norm > 0, self.norm, 1.0)
        self.n = [c / norm_safe for c in n]
        self.t2 = _cross(self.n, self.t1)
        self.b = _dot(e2, self.t1)
        self.c = self.norm / a_safe


def _cross(u: list, v: list) -> list:
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _dot(u: list, v: list) -> np.ndarray:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def face_polar(ref: FaceBasis, keys: FaceBasis) -> tuple[np.ndarray, np.ndarray]:
    r"""The polar factors D = R S of the deformation gradients D = B(X) B(X0)^{-1} of every
    face, in closed form (no iteration, no SVD); shapes (K, F, 3, 3).

    With B = Q diag(P, sqrt|n|) in each face's orthonormal frame (:class:`FaceBasis`),

    .. math:: D = Q \operatorname{diag}(A, h) Q_0^T, \quad A = P P_0^{-1}, \quad
              h = \sqrt{|n| / |n_0|},

    where A is upper triangular with a positive diagonal. Its polar factor is the rotation
    R_θ with cos θ = (A_00 + A_11) / r, sin θ = -A_01 / r, r = hypot(A_00 + A_11, A_01)
    (A_00 + A_11 > 0: never ambiguous), hence

    .. math:: R = Q \operatorname{diag}(R_θ, 1) Q_0^T, \quad
              S = Q_0 \operatorname{diag}(R_θ^T A, h) Q_0^T,

    R a proper rotation, S symmetric positive definite: det D = A_00 A_11 h > 0 for every
    face with area (a face cannot be inside out in its own frame; a reversed normal is a
    rotation). Degenerate faces give finite rubbish; the caller masks them.
    """
    ref_a = np.where(ref.a > 0, ref.a, 1.0)
    ref_c = np.where(ref.c > 0, ref.c, 1.0)
    a00 = keys.a / ref_a
    a11 = keys.c / ref_c
    a01 = (keys.b - keys.a * (ref.b / ref_a)) / ref_c
    h = np.sqrt(keys.norm / np.where(ref.norm > 0, ref.norm, 1.0))
    trace = a00 + a11
    r = np.hypot(trace, a01)
    r = np.where(r > 0, r, 1.0)
    cos, sin = trace / r, -a01 / r
    u1 = [cos * t1 + sin * t2 for t1, t2 in zip(keys.t1, keys.t2, strict=True)]
    u2 = [cos * t2 - sin * t1 for t1, t2 in zip(keys.t1, keys.t2, strict=True)]
    # R_θ^T A, symmetric: [[c A00, -s A00], [-s A00, c A11 - s A01]]
    s00, s01, s11 = cos * a00, -sin * a00, cos * a11 - sin * a01
    shape = (*keys.a.shape, 3, 3)
    rot, stretch = np.empty(shape), np.empty(shape)
    p, q, m = ref.t1, ref.t2, ref.n
    for i in range(3):
        for j in range(3):
            rot[..., i, j] = u1[i] * p[j] + u2[i] * q[j] + keys.n[i] * m[j]
            if j >= i:
                stretch[..., i, j] = (s00 * (p[i] * p[j]) + s01 * (p[i] * q[j] + q[i] * p[j])
                                      + s11 * (q[i] * q[j]) + h * (m[i] * m[j]))
            else:
                stretch[..., i, j] = stretch[..., j, i]
    return rot, stretch


def _components(n_vertices: int, faces: np.ndarray) -> np.ndarray:
    """Connected-component label of every vertex (a vertex no face uses is its own)."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    rows = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2]])
    cols = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0]])
    adj = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n_vertices, n_vertices))
    return connected_components(adj, directed=False)[1]


class DeformationField:
    """C1 curves of per-face rotations and stretches through keyframes, and the Poisson solve
    back to vertices.

    Parameters
    ----------
    keyframes : ndarray, shape (K, N, 3)
        The keyframes with their global pose removed (centred, turned onto each other), at their
        own sizes; the first is the reference X0.
    faces : ndarray, shape (M, 3)
    curve_through : callable
        ``curve_through(points, manifold, method=None, name="", check_points=True)``: the
        morph's C1 curve builder (its times, method, closure and tension).
    closed : bool
        Whether the morph loops (the last keyframe is then followed by the first).
    labels : sequence of str
        Names of the keyframes, for error messages.

    Attributes
    ----------
    valid : ndarray of bool, shape (M,)
        The faces the solve uses (the others follow their neighbours).
    acceptance : str
        What the space accepted, in figures: the largest turn of a face between keyframes
        and the share of the area left to neighbours (``space="auto"`` reports it).
    """

    def __init__(self, keyframes: np.ndarray, faces: np.ndarray, curve_through: Callable,
                 *, closed: bool = False, labels=None):
        import igl
        import scipy.sparse as sp

        keyframes = np.asarray(keyframes, dtype=float)
        k, n, _ = keyframes.shape
        self.faces = faces
        self.n_vertices = n
        x0 = keyframes[0]
        area = igl.doublearea(x0, faces) / 2
        rotations, stretches, self.valid, self.acceptance = self._polar_parts(
            keyframes, faces, area, closed, labels)
        # The Poisson system, on the reference mesh, is known once the faces it uses are.
        grad = igl.grad(x0, faces)  # (3F, N): all x-derivatives, then y, then z
        weight = sp.diags(np.tile(area * self.valid, 3))
        self.gt_a = (grad.T @ weight).tocsr()
        laplacian = (self.gt_a @ grad).tocsc()
        # One pinned vertex per connected component (through the faces the solve uses: a
        # vertex with none is a component of its own), then each component follows its mean.
        self.labels = _components(n, faces[self.valid])
        pins = np.unique(self.labels, return_index=True)[1]
        self.free = np.setdiff1d(np.arange(n), pins)
        # Three parts in two threads: the factorisation (SuperLU releases the GIL) and the
        # stretch curve beside the rotation curve (numpy's array passes release it too).
        # Measured on 7 crane keyframes of 20,000 faces: 437 -> 331 ms (median of 15), the
        # same results (tested), the same peak memory.
        with ThreadPoolExecutor(max_workers=2, thread_name_prefix="morph-build") as pool:
            factor = pool.submit(_factorise, laplacian[self.free][:, self.free].tocsc())
            stretch = pool.submit(self._stretch_slabs, stretches, grad, x0, curve_through)
            self._build_curves(keyframes, rotations, curve_through)
            stretch.result()
            del rotations, stretches
            try:
                self.solver = factor.result()
            except RuntimeError as exc:  # pragma: no cover - singular despite the pins
                raise DeformationSpaceError(
                    f"the deformation space's system cannot be factorised ({exc})") from None

    def _build_curves(self, keyframes: np.ndarray, rotations: np.ndarray,
                      curve_through: Callable) -> None:
        """The rotation and component-mean curves."""
        # Cubic segments as normalised quaternion Béziers with the slerp curve's end points
        # and velocities: C1 at the same junctions, no trigonometry per face and frame.
        self.rotation_curve = QuaternionCurve(
            curve_through(rotations, Power(SO3(), len(self.faces)), name="rotations",
                          check_points=False),  # proper rotations by construction
            form="normalised")
        means = np.stack([_component_means(y, self.labels) for y in keyframes])
        self.mean_curve = curve_through(means, Euclidean(*means.shape[1:]),
                                        name="components")

    def _stretch_slabs(self, stretches: np.ndarray, grad, x0: np.ndarray,
                       curve_through: Callable) -> None:
        """The stretch curve and its J0 S slabs."""
        faces = self.faces
        # Stretches with the flat metric of SPD(3): arithmetic in-betweens keep a bending
        # limb's compressed side at its length (see morph.manifolds.spd).
        stretch = _keep_positive(
            curve_through(stretches, Power(SPD(3, metric="euclidean"), len(faces)),
                          name="stretches", check_points=False))  # SPD by construction
        self.stretch_path = stretch
        # reference gradients per face: J0[f, d, c] = d/dx_d of coordinate c on face f
        g0 = np.asarray(grad @ x0).reshape(3, len(faces), 3)
        self.j0 = g0.transpose(1, 0, 2)
        # J0 S(t) from the control points J0 S_j (S symmetric: J0 D^T = J0 S R^T), per
        # segment as (d + 1, 9, F) slabs of entries for the solve's right-hand sides: the
        # products on contiguous entry slabs (a batched 3x3 matmul is three times slower).
        j0 = self.j0.reshape(-1, 9).T  # (9, F): entry 3 d + m of J0
        self._stretched_slabs = []
        for seg in stretch.segments:
            entries = np.ascontiguousarray(seg.reshape(len(seg), -1, 9).transpose(0, 2, 1))
            slab = np.empty(entries.shape)
            for d in range(3):
                for j in range(3):
                    slab[:, 3 * d + j] = (j0[3 * d] * entries[:, j] + j0[3 * d + 1]
                                          * entries[:, 3 + j] + j0[3 * d + 2] * entries[:, 6 + j])
            self._stretched_slabs.append(slab)

    @staticmethod
    def _polar_parts(keyframes, faces, area, closed: bool, labels):
        """Per-face rotations and stretches (K, F, 3, 3), which faces the solve uses, and what
        was accepted, in figures (a sentence).

        A face is left out of the solve (weight 0, identity rotation and stretch) when it has
        no area in the reference, collapses to no area in a keyframe (under DEGENERATE_AREA of
        its reference area), or turns by nearly a half-turn between consecutive keyframes (no
        clear direction: neighbouring faces could turn opposite ways; a face turned inside out
        between two keyframes is one). Its vertices then follow their neighbours. If such
        faces cover more than MAX_DROPPED_AREA of the surface, that is an error naming the
        keyframes.
        """
        ref = FaceBasis(keyframes[0], faces)
        valid = ref.area > 1e-12 * ref.scale**2
        keys = FaceBasis(keyframes, faces)
        total = float(area.sum())
        # A face that collapses to (nearly) no area in some keyframe has no orientation there
        # (its normal is rounding noise of either direction: determinants of +-1e-27 in
        # captured frames). Told apart by its area against its own area in the reference,
        # whatever the mesh's scale; it is left out of the solve and follows its neighbours.
        collapsed = (keys.area <= DEGENERATE_AREA * ref.area) & valid
        if area[collapsed.any(axis=0)].sum() > MAX_DROPPED_AREA * total:
            j = int(np.argmax(collapsed.sum(axis=1)))
            raise DeformationSpaceError(
                f"{_label(labels, j)}: {int(collapsed[j].sum())} faces collapse to no area; "
                "the deformation space needs faces that keep some area (use space='kendall')")
        valid &= ~collapsed.any(axis=0)
        rotations, stretches = face_polar(ref, keys)
        nxt = np.roll(rotations, -1, axis=0) if closed else rotations[1:]
        # The turn between consecutive rotations from tr(R_k^T R_k+1) = 1 + 2 cos(angle), the
        # sum of the entrywise products: no product of matrices. (Only compared with a limit
        # far from 0, where the cosine is well conditioned.)
        cos = (np.einsum("kfij,kfij->kf", rotations[: len(nxt)], nxt) - 1) / 2  # (pairs, F)
        turning = (cos < np.cos(HALF_TURN_LIMIT)) & valid
        if area[turning.any(axis=0)].sum() > MAX_DROPPED_AREA * total:
            j = int(np.argmax(turning.sum(axis=1)))
            rel = np.swapaxes(rotations[j], -1, -2) @ nxt[j]
            angle = np.linalg.norm(matrix_to_rotvec(rel[turning[j]]), axis=-1)
            raise DeformationSpaceError(
                f"between {_label(labels, j)} and {_label(labels, (j + 1) % len(keyframes))}, "
                f"{int(turning[j].sum())} faces turn by nearly a half-turn "
                f"({np.degrees(angle.max()):.0f}°), where the direction of turning is "
                "ambiguous; add a keyframe in between")
        valid &= ~turning.any(axis=0)
        rotations[:, ~valid] = np.eye(3)
        stretches[:, ~valid] = np.eye(3)
        # What the space accepted, in figures: the largest turn of a face it follows (from
        # its rotation vector: accurate at small angles), and the area left to neighbours.
        turn = 0.0
        if valid.any() and len(nxt):
            pair, face = np.unravel_index(np.argmin(np.where(valid, cos, np.inf)), cos.shape)
            rel = rotations[pair, face].T @ nxt[pair, face]
            turn = float(np.degrees(np.linalg.norm(matrix_to_rotvec(rel))))
        dropped = float(area[~valid].sum() / total) if total > 0 else 0.0
        acceptance = (f"the largest turn of a face between keyframes is {turn:.0f}° (refused "
                      f"from {np.degrees(HALF_TURN_LIMIT):.0f}°), {100 * dropped:.2g}% of the "
                      f"area is left to its neighbours (refused above "
                      f"{100 * MAX_DROPPED_AREA:.0f}%)")
        return rotations, stretches, valid, acceptance

    @cached_property
    def stretch_curve(self) -> BernsteinCurve:
        """S(t) per face in the Bernstein form (made on first use: the frames need only the
        J0 S slabs, and its raised control points would double the stretches' memory)."""
        return BernsteinCurve(self.stretch_path)

    @cached_property
    def stretched_reference(self) -> BernsteinCurve:
        """J0 S(t): the stretch curve with the reference gradients multiplied on (its control
        points J0 S_j), for :meth:`gradients`."""
        return BernsteinCurve(self.stretch_path, left=self.j0)

    def gradients(self, ts: np.ndarray) -> np.ndarray:
        """Target gradients g(t) = J0 D(t)^T = J0 S(t) R(t)^T per face, shape (T, 3F, 3) (rows
        as igl.grad's)."""
        r = self.rotation_curve(ts)  # (T, F, 3, 3)
        g = self.stretched_reference(ts) @ np.swapaxes(r, -1, -2)  # (T, F, 3 dirs, 3 coords)
        return g.transpose(0, 2, 1, 3).reshape(len(ts), -1, 3)

    def gradient_columns(self, ts: np.ndarray) -> np.ndarray:
        """:meth:`gradients` laid out as the solve's right-hand side columns, (3F, 3T):
        row d F + f, column 3 t + c. Computed on contiguous per-entry slabs (no batched 3×3
        products or transposes of (T, F, 3, 3) arrays): g_dc = sum_j (J0 S)_dj R_cj."""
        if not self.rotation_curve.large:  # few faces: the straightforward layout change
            return self.gradients(ts).transpose(1, 0, 2).reshape(-1, 3 * len(ts))
        idx, s = self.stretch_path.segment_index(ts)
        q = self.rotation_curve.per_face_quaternions(idx, s)  # (T, 4, F)
        x, y, z, w = (q[:, i].T for i in range(4))  # (F, T) views
        k = 2.0 / (x * x + y * y + z * z + w * w)
        xx, yy, zz, xy, xz, yz = k * x * x, k * y * y, k * z * z, k * x * y, k * x * z, k * y * z
        wx, wy, wz = k * w * x, k * w * y, k * w * z
        r = ((1 - yy - zz, xy - wz, xz + wy), (xy + wz, 1 - xx - zz, yz - wx),
             (xz - wy, yz + wx, 1 - xx - yy))
        n_faces = q.shape[-1]
        m = np.empty((len(ts), 9, n_faces))
        for i in np.unique(idx):
            sel = np.flatnonzero(idx == i)
            slabs = self._stretched_slabs[i]
            m[sel] = np.einsum("tk,kef->tef", bernstein(len(slabs) - 1, s[sel]), slabs)
        m = m.transpose(1, 2, 0)  # (9, F, T): entry 3 d + j of J0 S
        out = np.empty((3, n_faces, len(ts), 3))
        for d in range(3):
            for c in range(3):
                out[d, :, :, c] = (m[3 * d] * r[c][0] + m[3 * d + 1] * r[c][1]
                                   + m[3 * d + 2] * r[c][2])
        return out.reshape(3 * n_faces, 3 * len(ts))

    def vertices(self, ts: np.ndarray) -> np.ndarray:
        """The frames at times ts (in the keyframes' aligned, centred frame), shape (T, N, 3):
        one multi-right-hand-side solve for all of them."""
        ts = np.asarray(ts, dtype=float)
        rhs = np.empty((len(self.free), 3 * len(ts)))
        # The per-face curves a few frames at a time (their temporaries stay in cache), the
        # solve for all frames at once (one multi-right-hand-side back-substitution).
        for start in range(0, len(ts), CURVE_CHUNK):
            part = ts[start : start + CURVE_CHUNK]
            g = self.gradient_columns(part)
            rhs[:, 3 * start : 3 * (start + len(part))] = (self.gt_a @ g)[self.free]
        x = np.zeros((self.n_vertices, 3 * len(ts)))
        x[self.free] = self.solver.solve(rhs)
        x = x.reshape(self.n_vertices, len(ts), 3).transpose(1, 0, 2)
        shift = self.mean_curve(ts) - np.stack([_component_means(xi, self.labels) for xi in x])
        return x + shift[:, self.labels]


def _factorise(matrix):
    """SuperLU factors of the Poisson system (symmetric positive definite): an ordering of
    A + A^T with diagonal pivots (SuperLU's symmetric mode) halves the factor's fill and time
    against the default COLAMD (crane, 10k vertices: 370k against 637k entries, 32 against
    67 ms), and solves are faster too."""
    from scipy.sparse.linalg import splu

    return splu(matrix, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})


def _component_means(x: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Mean vertex of each connected component, shape (C, 3)."""
    count = np.bincount(labels).astype(float)
    return np.stack([np.bincount(labels, weights=x[:, c]) for c in range(3)], axis=1) / count[
        :, None]


def _label(labels, j: int) -> str:
    return labels[j] if labels is not None else f"keyframe {j}"
