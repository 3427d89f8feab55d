"""Mesh morphing in Kendall shape space: keyframes in, C1 world-space frames out.

A frame is

    X(t) = c(t) + s(t) · Z(t) · O(t)

with c the weighted centroid (a C1 curve in R^3), s the size (a C1 curve of log s), O an SO(3)
curve, and Z(t) a pre-shape on the C1 shape curve. All four are built by
:func:`morph.interpolate` with the same method, through the keyframes' values.

The gauge (NOTES section 8): the shape curve is defined only up to rotation, and geodesic
de Casteljau with an alignment at each step ends a segment on the next keyframe turned by some
rotation. So the keyframe pre-shapes are first aligned in sequence (each onto the previous one),
which gives the SO(3) keyframes O_j (the rotation back to each keyframe's world orientation), and
every point of the shape curve is turned onto a *reference curve*: the Euclidean cubic spline of
the aligned pre-shapes (no alignment inside). At a keyframe time that returns the aligned keyframe
exactly; in between it is C1 because both curves are.

Fast path: every pre-shape involved lies in the span of the K aligned keyframes, so the curves are
built on :class:`~morph.manifolds.KeyframeSpan` (3K×3 coefficients, O(K^2) per step), and the
frames come out of one matrix product with a Kronecker-expanded *frame matrix* (translation folded
in). :meth:`MeshMorph.reference_frames` is the straightforward implementation on full vertex
arrays; the tests check that both agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property

import numpy as np

from ..curves import METHODS
from ..errors import CutLocusError, InvalidInputError, KeyframeError
from ..manifolds import SO3, Euclidean, KendallShapes, KeyframeSpan
from ..types import ArrayLike, MeshLike, Weights
from .deformation import DeformationField
from .frames import KeyframeMorph, check_excursion

__all__ = ["MeshMorph", "POSES", "SPACES"]

POSES = ("interpolate", "fixed")
#: The shape spaces: Kendall's (global similarity removed) and the deformation space (per-face
#: rotations and stretches, for articulated motion).
SPACES = ("kendall", "deformation")
#: A pose curve that leaves the keyframes' range by more than this factor (sizes) or this many
#: extents (positions) is an error: it happens with very uneven keyframe times.
MAX_EXCURSION = 10.0


def _align_in_sequence(z: np.ndarray, full: KendallShapes):
    """Turn each pre-shape onto the previous (aligned) one; return the aligned pre-shapes and
    the rotations O_j with z_j = aligned_j @ O_j."""
    aligned = [z[0]]
    rotations = [np.eye(3)]
    for j in range(1, len(z)):
        r, _ = full.kabsch(z[j], aligned[-1])
        aligned.append(z[j] @ r)
        rotations.append(r.T)
    return np.stack(aligned), np.stack(rotations)


class MeshMorph(KeyframeMorph):
    """A C1 morph between keyframe meshes that share connectivity.

    Parameters
    ----------
    keyframes : sequence
        Paths, trimesh / pyvista meshes or (N, 3) vertex arrays (see :func:`load_keyframes`).
    faces : array_like, shape (M, 3), optional
        Needed when the keyframes are plain arrays.
    times : array_like, optional
        Keyframe times, strictly increasing, default 0, 1, ..., K - 1 (closed: K + 1 entries, the
        last being the time of return to the first keyframe).
    method : {"optimal", "alpha", "geodesic"}, default: "optimal"
        The curve method in shape space (see :func:`morph.interpolate`). The vertex blends that
        most tools use are :class:`~morph.mesh.blend.VertexBlend`.
    closed : bool, default: False
        Loop back to the first keyframe.
    weights : "area", "uniform" or array_like, default: "area"
        Vertex weights of the shape metric (see :func:`vertex_weights`).
    pose : {"interpolate", "fixed"}, default: "interpolate"
        "interpolate": centroid, size (log scale) and orientation (SO(3)) follow C1 curves through
        the keyframes' values, so every keyframe is reproduced in world coordinates. "fixed":
        every frame in the first keyframe's position and orientation; only shape and size change.

    Attributes
    ----------
    keyframes : ndarray (K, N, 3)
    faces : ndarray (M, 3)
    times : ndarray (K,) or (K + 1,) when closed
    weights : ndarray (N,)
        The vertex weights of the shape metric (sum 1).
    shape_curve : PiecewiseBezier
        The C1 curve in shape space, on :class:`KeyframeSpan` coefficients:
        ``span.vertices(shape_curve(t))`` are pre-shapes (before the gauge fix, see
        :meth:`shapes` for the gauge-fixed ones).
    span : KeyframeSpan
    reference_curve, log_size_curve, centroid_curve, orientation_curve : PiecewiseBezier
        The gauge reference and the pose curves (the last two only with pose="interpolate").
    centroids, sizes, orientations, aligned_preshapes : ndarray
        The keyframes' weighted centroids (K, 3), sizes (K,), world rotations O_j (K, 3, 3) and
        sequentially aligned pre-shapes (K, N, 3): keyframe j = c_j + s_j P_j O_j.

    Examples
    --------
    >>> from morph import MeshMorph, example_keyframes
    >>> m = MeshMorph.from_files(example_keyframes("tube"))
    >>> m.frames(m.sample_times(60)).shape
    (60, 3074, 3)
    """

    def __init__(
        self,
        keyframes: Sequence[MeshLike],
        faces: ArrayLike | None = None,
        *,
        times: ArrayLike | None = None,
        method: str = "optimal",
        closed: bool = False,
        weights: Weights = "area",
        pose: str = "interpolate",
        space: str = "kendall",
    ):
        if method not in METHODS:
            raise InvalidInputError(
                f"`method` must be one of {', '.join(METHODS)}, got {method!r} (the vertex "
                "blends 'linear' and 'vertex-spline' are VertexBlend)")
        if pose not in POSES:
            raise InvalidInputError(f"`pose` must be one of {', '.join(POSES)}, got {pose!r}")
        if space not in SPACES:
            raise InvalidInputError(f"`space` must be one of {', '.join(SPACES)}, got {space!r}")
        super().__init__(keyframes, faces, times=times, closed=closed, weights=weights)
        self.method, self.pose, self.space = method, pose, space
        k, n, _ = self.keyframes.shape
        full = KendallShapes(n, weights=self.weights)
        self.centroids = full.centroid(self.keyframes)
        centred = self.keyframes - self.centroids[:, None, :]
        self.sizes = full.centroid_size(centred)
        aligned, self.orientations = _align_in_sequence(centred / self.sizes[:, None, None], full)
        self.aligned_preshapes = aligned
        if space == "deformation":
            self.deformation = DeformationField(
                aligned * self.sizes[:, None, None], self.faces, self.curve_through,
                closed=self.closed, labels=[p.name for p in self.source_paths] or None)
        else:
            self._build_shape_curves()
        if self.pose == "interpolate":
            self._build_pose_curves()

    def _build_shape_curves(self) -> None:
        """The Kendall space's curves: the shape curve on the span, its gauge reference, and
        the log-size curve."""
        k = len(self.keyframes)
        self.span = KeyframeSpan(self.aligned_preshapes, self.weights)
        coeffs = np.stack([self.span.keyframe(j) for j in range(k)])
        try:
            self.shape_curve = self.curve_through(coeffs, self.span)
        except CutLocusError:
            raise KeyframeError(
                "two consecutive keyframes are at the maximal shape distance, where the "
                "shape-space geodesic is not unique; add a keyframe in between") from None
        self.reference_curve = self.curve_through(
            coeffs, Euclidean(*self.span.point_shape),
            "geodesic" if self.method == "geodesic" else "optimal")
        self.log_size_curve = self.curve_through(np.log(self.sizes)[:, None], Euclidean(1))
        lo, hi = np.log(self.sizes.min()), np.log(self.sizes.max())
        check_excursion(
            self.log_size_curve,
            lambda x: np.exp(np.maximum(x[:, 0] - hi, lo - x[:, 0])), MAX_EXCURSION,
            "the size (relative to the keyframes' range)", "method 'geodesic'")

    def _build_pose_curves(self) -> None:
        """C1 curves of the keyframes' centroids (R^3) and orientations (SO(3))."""
        self.centroid_curve = self.curve_through(self.centroids, Euclidean(3))
        # In units of the largest size (coordinates may be ~1e200: no squares of them).
        unit = float(self.sizes.max())
        box_lo, box_hi = self.centroids.min(axis=0) / unit, self.centroids.max(axis=0) / unit
        reach = float(np.linalg.norm(box_hi - box_lo)) + 1.0
        check_excursion(
            self.centroid_curve,
            lambda c: np.linalg.norm(np.maximum(c / unit - box_hi, 0)
                                     + np.maximum(box_lo - c / unit, 0), axis=1) / reach,
            MAX_EXCURSION,
            "the position (outside the keyframes' positions, relative to their extent)",
            "method 'geodesic'")
        try:
            self.orientation_curve = self.curve_through(self.orientations, SO3())
        except CutLocusError:
            raise KeyframeError(
                "two consecutive keyframes are turned by a half-turn relative to each other: "
                "the direction of turning is ambiguous; add a keyframe in between or use "
                "pose='fixed'") from None

    # -- evaluation --------------------------------------------------------------------------
    def shape_coefficients(self, ts: ArrayLike) -> np.ndarray:
        """Gauge-fixed pre-shapes Z(t) as span coefficients, shape (F, 3K, 3) (Kendall space)."""
        self._needs_kendall("shape_coefficients")
        a = self.shape_curve(ts)
        r, _ = self.span.kabsch(a, self.reference_curve(ts))
        return a @ r

    def _needs_kendall(self, what: str) -> None:
        if self.space != "kendall":
            raise InvalidInputError(f"`{what}` exists in the Kendall space only (this morph's "
                                    f"space is {self.space!r})")

    def shapes(self, ts: ArrayLike) -> np.ndarray:
        """Pre-shapes Z(t) of the frames (centred, unit weighted norm), shape (F, N, 3)."""
        if self.space != "kendall":
            return super().shapes(ts)
        return self.span.vertices(self.shape_coefficients(self.check_ts(ts)))

    def pose_at(self, ts: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Size (F,), orientation (F, 3, 3) and centroid (F, 3) at each time. In the deformation
        space the size is 1: the stretches carry it."""
        ts = self.check_ts(ts)
        f = len(ts)
        size = (np.ones(f) if self.space == "deformation"
                else np.exp(self.log_size_curve(ts)[:, 0]))
        if self.pose == "interpolate":
            return size, self.orientation_curve(ts), self.centroid_curve(ts)
        return size, np.broadcast_to(self.orientations[0], (f, 3, 3)), np.broadcast_to(
            self.centroids[0], (f, 3))

    def _compute_frames(self, ts: np.ndarray, dtype: np.dtype) -> np.ndarray:
        if self.space == "kendall":
            return super()._compute_frames(ts, dtype)
        _, rot, centre = self.pose_at(ts)
        local = self.deformation.vertices(ts)
        return (centre[:, None, :] + local @ rot).astype(dtype, copy=False)

    def frame_coefficients(self, ts: ArrayLike) -> np.ndarray:
        """Rows of the frame GEMM, shape (F, 9K + 3): s(t) Z(t) O(t) as span coefficients, then
        the centroid c(t)."""
        self._needs_kendall("frame_coefficients")
        ts = self.check_ts(ts)
        z = self.shape_coefficients(ts)
        size, rot, centre = self.pose_at(ts)
        b = (z @ rot) * size[:, None, None]
        return np.concatenate([b.reshape(len(ts), -1), centre], axis=1)

    #: Above this many bytes the Kronecker-expanded frame matrix is not built (it is
    #: (9K + 3) x 3N): frames then come from three GEMMs on the (3K x N) keyframe rows, a few
    #: times slower.
    FRAME_MATRIX_MAX_BYTES = 256 * 2**20

    @property
    def uses_frame_matrix(self) -> bool:
        """Whether frames come from one GEMM with :attr:`frame_matrix` (else three smaller)."""
        rows = 9 * len(self.keyframes) + 3
        return rows * 3 * self.n_vertices * 8 <= self.FRAME_MATRIX_MAX_BYTES

    @cached_property
    def _keyframe_rows(self) -> np.ndarray:
        """P^T, shape (3K, N): row 3j + a is coordinate a of keyframe j's aligned pre-shape."""
        return np.ascontiguousarray(self.span.keyframe_matrix.T)

    @cached_property
    def frame_matrix(self) -> np.ndarray:
        """The Kronecker-expanded span matrix E[(3j + a, c), (n, b)] = P_j[n, a] δ_cb plus three
        rows of ones that add the centroid, (9K + 3, 3N): the whole frame, pose included, is one
        row times this matrix, and all frames are one contiguous GEMM."""
        n = self.n_vertices
        pf = self.span.keyframe_matrix  # (N, 3K)
        expanded = np.zeros((pf.shape[1], 3, n, 3))
        for c in range(3):
            expanded[:, c, :, c] = pf.T
        ones = np.zeros((3, n, 3))
        for c in range(3):
            ones[c, :, c] = 1.0
        return np.concatenate([expanded.reshape(-1, 3 * n), ones.reshape(3, 3 * n)])

    #: Up to this many frames at once, frames come from the (N, 3K) keyframe matrix, one small
    #: product per frame: a single row times the expanded frame matrix would read all of it.
    FEW_FRAMES = 4

    def _frames_from_rows(self, rows: np.ndarray, dtype: np.dtype) -> np.ndarray:
        n_coef = 9 * len(self.keyframes)
        if len(rows) <= self.FEW_FRAMES:
            b = rows[:, :n_coef].reshape(len(rows), -1, 3)
            p = self.span.keyframe_matrix.astype(dtype, copy=False)
            return (p @ b + rows[:, None, n_coef:]).astype(dtype, copy=False)
        if self.uses_frame_matrix:
            return super()._frames_from_rows(rows, dtype)
        b = rows[:, :n_coef].reshape(len(rows), -1, 3)
        keyframe_rows = self._keyframe_rows.astype(dtype, copy=False)
        out = np.empty((len(rows), self.n_vertices, 3), dtype=dtype)
        for c in range(3):
            out[:, :, c] = b[:, :, c] @ keyframe_rows + rows[:, n_coef + c : n_coef + c + 1]
        return out

    def reference_frames(self, ts: ArrayLike, chunk: int = 8) -> np.ndarray:
        """The frames computed the straightforward way, on full vertex arrays.

        Same construction but with no span trick: the shape curve is built and evaluated with
        geodesic de Casteljau on (N, 3) pre-shapes in ``KendallShapes(N, weights)``, the
        reference curve on (N, 3) arrays, and the pose applied to the vertex arrays. O(N) per
        de Casteljau step: slow, and the oracle for the fast path. Evaluated ``chunk`` frames at
        a time to bound memory.
        """
        self._needs_kendall("reference_frames")
        ts = self.check_ts(ts)
        n = self.n_vertices
        full = KendallShapes(n, weights=self.weights)
        shape = self.curve_through(self.aligned_preshapes, full)
        ref_method = "geodesic" if self.method == "geodesic" else "optimal"
        reference = self.curve_through(self.aligned_preshapes, Euclidean(n, 3), ref_method)
        out = np.empty((len(ts), n, 3))
        for i in range(0, len(ts), chunk):
            part = ts[i : i + chunk]
            z = shape(part)
            r, _ = full.kabsch(z, reference(part))
            size, rot, centre = self.pose_at(part)
            out[i : i + chunk] = centre[:, None, :] + size[:, None, None] * (z @ r @ rot)
        return out

    def __repr__(self) -> str:
        k, n, _ = self.keyframes.shape
        return (f"MeshMorph({k} keyframes, {n} vertices, method={self.method!r}, "
                f"space={self.space!r}, pose={self.pose!r}{', closed' if self.closed else ''})")
