"""Fast evaluators of composite Bézier curves where geodesic de Casteljau has a closed form.

:class:`~morph.curves.PiecewiseBezier` evaluates any manifold's curve by geodesic de Casteljau,
d (d + 1) / 2 Log/Exp steps per point. Two spaces the mesh morphs use all the time have much
cheaper exact forms of the same curve:

- flat spaces (R^n, SPD with the flat metric): de Casteljau with straight-line steps is the
  Bernstein form, one matrix product per segment (:class:`BernsteinCurve`);
- SO(3): the geodesic between two rotations is the slerp between their unit quaternions (on one
  hemisphere), so de Casteljau runs on 4-vectors with no matrix Log/Exp (:class:`QuaternionCurve`).

Both wrap a built curve and give the same points to rounding; the tests check that.

Reference: K. Shoemake, *Animating rotation with quaternion curves*, SIGGRAPH 1985.
"""

from __future__ import annotations

from functools import lru_cache
from math import comb

import numpy as np

from ..errors import InvalidInputError
from ..manifolds.so3 import (
    matrix_to_quat,
    quat_components_to_matrix,
    quat_product_components,
    quat_to_matrix,
    rotvec_to_quat_components,
)
from .composite import PiecewiseBezier, inner_control_steps

__all__ = ["BernsteinCurve", "QuaternionCurve", "bernstein", "GATHER_MAX", "QUATERNION_FORMS"]

#: How :class:`QuaternionCurve` evaluates a cubic segment: "slerp" is geodesic de Casteljau
#: (exactly the curve on SO(3)); "normalised" is the cubic Bézier in R^4 of the same end points
#: and end velocities, normalised (C1 at the same junctions, no trigonometry: ~5x cheaper).
QUATERNION_FORMS = ("slerp", "normalised")

#: Points of at most this many numbers (pose curves) are gathered per frame and evaluated in
#: one batched product; larger ones (a rotation or stretch per face) one segment at a time.
GATHER_MAX = 4096


@lru_cache(maxsize=16)
def _binomials(degree: int) -> tuple[np.ndarray, np.ndarray]:
    k = np.arange(degree + 1)
    return k, np.array([comb(degree, j) for j in k], dtype=float)


def bernstein(degree: int, s: np.ndarray) -> np.ndarray:
    """The Bernstein polynomials C(d, k) s^k (1 - s)^(d - k) at s.

    Parameters
    ----------
    degree : int
    s : array_like, shape (m,)

    Returns
    -------
    ndarray, shape (m, degree + 1)
    """
    k, binom = _binomials(degree)
    s = np.asarray(s, dtype=float)[:, None]
    return binom * s**k * (1.0 - s) ** (degree - k)


def _by_degree(degrees: np.ndarray, idx: np.ndarray):
    """(degree, frames of that degree) for the segments idx of each frame."""
    deg = degrees[idx]
    for d in np.unique(deg):
        yield int(d), np.flatnonzero(deg == d)


class QuaternionCurve:
    """A composite Bézier curve on SO(3) (or SO(3)^F) evaluated by slerp de Casteljau on unit
    quaternions.

    The geodesic of SO(3) between R and R' is the slerp between their quaternions q and ±q'
    (the sign that makes the arc shorter), at the same parameter: the same curve as geodesic
    de Casteljau on rotation matrices, at a fraction of the cost (no matrix Log/Exp per step).
    Control points are converted once, with consecutive ones on the same hemisphere, and the
    angles of the control polygon (the first de Casteljau level) are computed once too. All
    segments of one degree are evaluated together.

    Parameters
    ----------
    curve : PiecewiseBezier
        A built curve on :class:`~morph.manifolds.SO3` or a power of it.

    Attributes
    ----------
    curve : PiecewiseBezier
    degrees : ndarray of int
        Each segment's degree.
    quats, arcs : dict
        Per degree: the segments' control quaternions and control-polygon angles (the
        normalised form keeps its cubics only as ``normalised``).
    batch_shape : tuple
        () for a curve of single rotations, (F,) for one rotation per face.
    """

    def __init__(self, curve: PiecewiseBezier, form: str = "slerp"):
        if form not in QUATERNION_FORMS:
            raise InvalidInputError(f"`form` must be one of {QUATERNION_FORMS}, got {form!r}")
        self.curve = curve
        self.form = form
        self.degrees = np.array([len(seg) - 1 for seg in curve.segments])
        self.quats: dict[int, np.ndarray] = {}
        self.arcs: dict[int, tuple] = {}
        self.slot = np.empty(len(curve.segments), dtype=int)  # position within its degree
        # Each knot converted once (two segments share it); the inner control points
        # Exp_{p_k}(c w_k) = p_k exp(c w_k) as quaternion products q_k exp(c w_k / 2) when the
        # curve has its knot velocities (no matrix conversion), else converted. Built
        # component-first, (S, d + 1, 4, ...).
        knots = np.moveaxis(matrix_to_quat(curve.points), -1, 1)  # (n, 4, ...)
        n = len(knots)
        w = curve.knot_velocities
        w = None if w is None else np.moveaxis(np.asarray(w, dtype=float), -1, 1)  # (n, 3, .)
        self.large = knots[0].size > GATHER_MAX
        self.batch_shape = knots.shape[2:]  # () for one rotation, (F,) per face
        lengths = np.diff(curve.times)
        for d in np.unique(self.degrees):
            ids = np.flatnonzero(self.degrees == d)
            q = np.empty((len(ids), d + 1) + knots.shape[1:])
            q[:, 0], q[:, d] = knots[ids], knots[(ids + 1) % n]
            for slot, i in enumerate(ids):  # segment by segment: no stacked copy of them all
                if w is None:
                    q[slot, 1:d] = np.moveaxis(matrix_to_quat(curve.segments[i][1:d]), -1, 1)
                    continue
                for c, (k, step) in enumerate(inner_control_steps(i, n, lengths[i], d)):
                    q[slot, 1 + c] = quat_product_components(
                        knots[k], rotvec_to_quat_components(step * w[k]))
            for j in range(1, d + 1):  # consecutive control points on one hemisphere
                flip = _dot4(q[:, j : j + 1], q[:, j - 1 : j]) < 0  # (S, 1, ...)
                np.negative(q[:, j], out=q[:, j], where=flip)
            self.slot[ids] = np.arange(len(ids))
            if form == "normalised" and d == 3:
                # Inner control points moved to the tangent planes at the ends, q_0 +
                # Log_{q_0} q_1 and q_3 + Log_{q_3} q_2: the normalised cubic then leaves and
                # reaches its ends with the velocities 3 Log of the slerp curve (so the same
                # C1 junctions). In place: the cubics' slerp points are not kept.
                for end, inner in ((0, 1), (3, 2)):
                    q0, q1 = q[:, end : end + 1], q[:, inner : inner + 1]  # views
                    c = _dot4(q0, q1)[:, :, None]
                    diff = q1 - c * q0
                    sin = np.sqrt(_dot4(diff, diff))[:, :, None]
                    theta = np.arctan2(sin, c)
                    scale = np.divide(theta, sin, out=np.ones_like(sin), where=sin > 1e-300)
                    q1[...] = q0 + scale * diff
                self.normalised = q if self.large else np.moveaxis(q, 2, -1)
                continue
            if not self.large:  # components last for the gathered evaluation
                q = np.moveaxis(q, 2, -1)
            self.quats[int(d)] = q
            self.arcs[int(d)] = (_arc_components(q[:, :-1], q[:, 1:]) if self.large
                                 else _arc(q[:, :-1], q[:, 1:]))

    def __call__(self, ts: np.ndarray) -> np.ndarray:
        """Rotations at times ts, shape (T, 3, 3) or (T, F, 3, 3)."""
        return self.at(*self.curve.segment_index(ts))

    def at(self, idx: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Rotations at segment indices and local parameters (see ``segment_index``)."""
        if self.large:
            return self._at_per_face(idx, s)
        shape = (*self.batch_shape, 4)
        out = np.empty((len(idx),) + shape)
        for d, sel in _by_degree(self.degrees, idx):
            # All segments of a degree at once (gathered: the points are small).
            slot = self.slot[idx[sel]]
            if d == 3 and self.form == "normalised":
                p = np.einsum("tk,tk...->t...", bernstein(3, s[sel]), self.normalised[slot])
                out[sel] = p  # normalised by quat_to_matrix
                continue
            q = self.quats[d][slot]  # (T, d + 1, ..., 4)
            arc = tuple(a[slot] for a in self.arcs[d])
            local = s[sel].reshape((-1, 1) + (1,) * (q.ndim - 3))
            b = _slerp(q[:, :-1], q[:, 1:], local, arc)  # polygon angles reused
            while b.shape[1] > 1:
                b = _slerp(b[:, :-1], b[:, 1:], local)
            out[sel] = b[:, 0]
        return quat_to_matrix(out)

    def _at_per_face(self, idx: np.ndarray, s: np.ndarray) -> np.ndarray:
        return _components_to_matrix(self.per_face_quaternions(idx, s))

    def per_face_quaternions(self, idx: np.ndarray, s: np.ndarray) -> np.ndarray:
        """A rotation per face, as component-major unit quaternions (T, 4, F) (x, y, z, w):
        one segment at a time, broadcast over its frames, so that every dot product and norm is
        a sum of four contiguous slabs (a reduction over a trailing axis of 4 is slow). The
        normalised form's quaternions are not normalised (the conversion to matrices does it).
        """
        n_faces = self.batch_shape[-1]
        out = np.empty((len(idx), 4, n_faces))
        for i in np.unique(idx):
            sel = np.flatnonzero(idx == i)
            d, slot = int(self.degrees[i]), self.slot[i]
            if d == 3 and self.form == "normalised":
                out[sel] = np.einsum("tk,kcf->tcf", bernstein(3, s[sel]), self.normalised[slot])
                continue
            q = self.quats[d][slot]  # (d + 1, 4, F)
            theta, sin_theta, cos_theta = (a[slot] for a in self.arcs[d])  # (d, F)
            local = s[sel].reshape(-1, 1, 1)
            b = _slerp_components(q[:-1], q[1:], local, theta, sin_theta, cos_theta)
            while b.shape[1] > 1:
                q0, q1 = b[:, :-1], b[:, 1:]
                c = _dot4(q0, q1)
                diff = q1 - c[:, :, None] * q0
                sin_b = np.sqrt(_dot4(diff, diff))  # = sin θ for unit quaternions
                b = _slerp_components(q0, q1, local, np.arctan2(sin_b, c), sin_b, c)
            out[sel] = b[:, 0]
        return out


def _arc_components(q0: np.ndarray, q1: np.ndarray) -> tuple:
    """:func:`_arc` of component-major quaternions (S, d, 4, F): angles (S, d, F)."""
    c = np.sum(q0 * q1, axis=2)
    diff = q1 - c[:, :, None] * q0
    theta = np.arctan2(np.sqrt(np.sum(diff * diff, axis=2)), c)
    return theta, np.sin(theta), np.cos(theta)


def _arc(q0: np.ndarray, q1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angle θ between unit quaternions on one hemisphere (by atan2, accurate near 0), with its
    sine and cosine, shapes (...)."""
    c = np.sum(q0 * q1, axis=-1)
    theta = np.arctan2(np.linalg.norm(q1 - c[..., None] * q0, axis=-1), c)
    return theta, np.sin(theta), np.cos(theta)


def _slerp_components(q0: np.ndarray, q1: np.ndarray, s: np.ndarray, theta: np.ndarray,
                      sin_theta: np.ndarray, cos_theta: np.ndarray) -> np.ndarray:
    """:func:`_slerp` on component-major quaternions (..., 4, F), angles (..., F)."""
    st = s * theta
    tiny = sin_theta < 1e-300
    w1 = np.divide(np.sin(st), sin_theta, out=np.broadcast_to(s, st.shape).copy(),
                   where=~tiny)
    w0 = np.cos(st) - cos_theta * w1
    return w0[..., None, :] * q0 + w1[..., None, :] * q1


def _dot4(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot products of component-major quaternions (T, d, 4, F) -> (T, d, F)."""
    return (a[:, :, 0] * b[:, :, 0] + a[:, :, 1] * b[:, :, 1] + a[:, :, 2] * b[:, :, 2]
            + a[:, :, 3] * b[:, :, 3])


def _components_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (T, F, 3, 3) of component-major quaternions (T, 4, F) (x, y, z, w),
    normalised on the way."""
    return quat_components_to_matrix(q[:, 0], q[:, 1], q[:, 2], q[:, 3])


def _slerp(q0: np.ndarray, q1: np.ndarray, s: np.ndarray, arc=None) -> np.ndarray:
    """Great-circle interpolation of unit quaternions at parameter s (broadcast).

    Weights w1 = sin(sθ) / sin θ and w0 = sin((1 - s)θ) / sin θ = cos(sθ) - cos θ w1 (one sine,
    one cosine, one division); w1 = s where sin θ vanishes (equal points)."""
    theta, sin_theta, cos_theta = _arc(q0, q1) if arc is None else arc
    st = s * theta
    tiny = sin_theta < 1e-300
    w1 = np.divide(np.sin(st), sin_theta, out=np.broadcast_to(s, st.shape).copy(),
                   where=~tiny)
    w0 = np.cos(st) - cos_theta * w1
    return w0[..., None] * q0 + w1[..., None] * q1


class BernsteinCurve:
    """A composite Bézier curve in a flat space (R^n, SPD(3)^F with the flat metric) evaluated
    as Bernstein-weighted sums of its control points: one matrix product per segment instead
    of d(d + 1)/2 de Casteljau steps. The same curve (de Casteljau with straight-line steps is
    the Bernstein form). With ``left``, (F, 3, 3), it returns ``left @ S(t)`` for the price of
    ``S(t)``: the product is taken once, on the control points. Segments are raised to the
    highest degree (exact in a flat space), so that all frames are one batched product.

    Parameters
    ----------
    curve : PiecewiseBezier
        A built curve on a flat space.
    left : ndarray, optional
        Matrices multiplied onto every point from the left.

    Attributes
    ----------
    curve : PiecewiseBezier
    degree : int
    controls : ndarray, shape (n_segments, degree + 1, n)
        The (raised) control points, flattened.
    """

    def __init__(self, curve: PiecewiseBezier, left: np.ndarray | None = None):
        self.curve = curve
        segs = curve.segments if left is None else [left @ seg for seg in curve.segments]
        top = max(len(seg) for seg in segs) - 1
        self.degree = top
        self.controls = np.stack([_elevate(seg.reshape(len(seg), -1), top) for seg in segs])
        self.shape = curve.segments[0].shape[1:]

    def __call__(self, ts: np.ndarray) -> np.ndarray:
        return self.at(*self.curve.segment_index(ts))

    def at(self, idx: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Points at segment indices and local parameters (see ``segment_index``)."""
        weights = bernstein(self.degree, s)  # (T, d + 1)
        if self.controls[0].size <= GATHER_MAX:
            out = np.matmul(weights[:, None, :], self.controls[idx])[:, 0]
        else:  # large points (one per face): no gathered copies, one product per segment
            out = np.empty((len(idx), self.controls.shape[2]))
            for i in np.unique(idx):
                sel = np.flatnonzero(idx == i)
                out[sel] = weights[sel] @ self.controls[i]
        return out.reshape((len(idx),) + self.shape)


def _elevate(b: np.ndarray, degree: int) -> np.ndarray:
    """Control points (d + 1, n) of a Bézier curve raised to ``degree`` (same curve):
    b'_j = j/(d+1) b_{j-1} + (1 - j/(d+1)) b_j, once per degree step."""
    while len(b) - 1 < degree:
        d1 = len(b)
        j = np.arange(d1 + 1)[:, None] / d1
        padded = np.concatenate([np.zeros((1,) + b.shape[1:]), b, np.zeros((1,) + b.shape[1:])])
        b = j * padded[:-1] + (1 - j) * padded[1:]
    return b
