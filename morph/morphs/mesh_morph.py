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

The curves are built on full (N, 3) pre-shapes, each knot velocity from a bounded band of
neighbouring keyframes (:func:`~morph.curves.velocities.development_counts`): linear in K and N.
Evaluation: every point of a segment lies in the span of that segment's control points, so each
segment is evaluated on 12 × 3 coefficients with a 12 × 12 Gram and its frames are its
(N × 13) basis times them (:class:`~morph.morphs.segments.SegmentSpans`; compiled kernels for
large calls): the cost of a frame does not depend on K. :meth:`MeshMorph.reference_frames` is
the straightforward evaluation on full vertex arrays; the tests check that both agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property

import numpy as np

from ..curves import METHODS, BernsteinCurve, PiecewiseBezier, QuaternionCurve, segment_index
from ..errors import CutLocusError, InvalidInputError, KeyframeError
from ..manifolds import SO3, Euclidean, KendallShapes
from ..types import ArrayLike, MeshLike, Weights
from .base import KeyframeMorph, check_excursion, warn_input
from .basis_kernel import use_kernel
from .deformation import DeformationField
from .pose_kernel import PoseTables, evaluate_pose
from .segments import SegmentSpans

__all__ = ["MeshMorph", "POSES", "SPACES", "align_in_sequence"]

POSES = ("interpolate", "fixed")
#: The shape spaces: Kendall's (global similarity removed) and the deformation space (per-face
#: rotations and stretches, for articulated motion).
SPACES = ("kendall", "deformation")
#: A pose curve that leaves the keyframes' range by more than this factor (sizes) or this many
#: extents (positions) is an error: it happens with very uneven keyframe times.
MAX_EXCURSION = 10.0
#: Warn (InputWarning) when frames grow beyond this multiple of the largest keyframe size, or
#: stray further than this (in the same units as MAX_EXCURSION) outside the keyframes'
#: positions: legal, but usually the sign of very uneven keyframe times.
WARN_EXCURSION_SIZE, WARN_EXCURSION_POSITION = 1.5, 0.5


def align_in_sequence(z: np.ndarray, full: KendallShapes):
    """Turn each pre-shape onto the previous (aligned) one.

    Parameters
    ----------
    z : ndarray, shape (K, k, d)
        Pre-shapes.
    full : KendallShapes
        Their space (its metric's weights).

    Returns
    -------
    aligned : ndarray, shape (K, k, d)
    rotations : ndarray, shape (K, d, d)
        O_j with z_j = aligned_j @ O_j.
    """
    aligned = [z[0]]
    rotations = [np.eye(z.shape[-1])]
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
        most tools use are :class:`~morph.morphs.blend.VertexBlend`.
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
        The C1 curve in shape space on (N, 3) pre-shapes (before the gauge fix, see
        :meth:`shapes` for the gauge-fixed ones).
    segments : SegmentSpans
        The shape curve and its gauge reference, segment by segment on local spans (Kendall).
    log_size_curve, centroid_curve, orientation_curve : PiecewiseBezier
        The pose curves (the last two only with pose="interpolate").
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
        aligned, self.orientations = align_in_sequence(centred / self.sizes[:, None, None], full)
        self.aligned_preshapes = aligned
        if space == "deformation":
            self.deformation = DeformationField(
                aligned * self.sizes[:, None, None], self.faces, self.curve_through,
                closed=self.closed, labels=[p.name for p in self.source_paths] or None)
        self.excursion_warnings: list[str | None] = []
        if space != "deformation":
            self._build_shape_curves()
        if self.pose == "interpolate":
            self._build_pose_curves()
        warn_input(self.excursion_warnings)  # after every check passed: no warning, then error

    def _build_shape_curves(self) -> None:
        """The Kendall space's curves: the shape curve and its gauge reference (kept segment
        by segment on local spans, :class:`~morph.morphs.segments.SegmentSpans`), and the
        log-size curve."""
        n = self.n_vertices
        full = KendallShapes(n, weights=self.weights)
        try:
            shape = self.curve_through(self.aligned_preshapes, full)
        except CutLocusError:
            raise KeyframeError(
                "two consecutive keyframes are at the maximal shape distance, where the "
                "shape-space geodesic is not unique; add a keyframe in between") from None
        reference = self.curve_through(
            self.aligned_preshapes, Euclidean(n, 3),
            "geodesic" if self.method == "geodesic" else "optimal")
        self.segments = SegmentSpans(shape, reference, self.weights)
        self.log_size_curve = self.curve_through(np.log(self.sizes)[:, None], Euclidean(1))
        lo, hi = np.log(self.sizes.min()), np.log(self.sizes.max())
        self.excursion_warnings.append(check_excursion(
            self.log_size_curve,
            lambda x: np.exp(np.maximum(x[:, 0] - hi, lo - x[:, 0])), MAX_EXCURSION,
            "the size (relative to the keyframes' range)", "method 'geodesic'",
            warn_at=WARN_EXCURSION_SIZE))

    @cached_property
    def shape_curve(self) -> PiecewiseBezier:
        """The C1 curve in shape space on (N, 3) pre-shapes (before the gauge fix: see
        :meth:`shapes` for the gauge-fixed ones). Kendall space only."""
        self._needs_kendall("shape_curve")
        seg = self.segments
        return PiecewiseBezier(KendallShapes(self.n_vertices, weights=self.weights), seg.times,
                               [seg.control_points(k) for k in range(len(seg.bases))],
                               closed=self.closed, method=self.method)

    def _build_pose_curves(self) -> None:
        """C1 curves of the keyframes' centroids (R^3) and orientations (SO(3))."""
        self.centroid_curve = self.curve_through(self.centroids, Euclidean(3))
        # In units of the largest size (coordinates may be ~1e200: no squares of them).
        unit = float(self.sizes.max())
        box_lo, box_hi = self.centroids.min(axis=0) / unit, self.centroids.max(axis=0) / unit
        reach = float(np.linalg.norm(box_hi - box_lo)) + 1.0
        self.excursion_warnings.append(check_excursion(
            self.centroid_curve,
            lambda c: np.linalg.norm(np.maximum(c / unit - box_hi, 0)
                                     + np.maximum(box_lo - c / unit, 0), axis=1) / reach,
            MAX_EXCURSION,
            "the position (outside the keyframes' positions, relative to their extent)",
            "method 'geodesic'", warn_at=WARN_EXCURSION_POSITION))
        try:
            self.orientation_curve = self.curve_through(self.orientations, SO3())
        except CutLocusError:
            raise KeyframeError(
                "two consecutive keyframes are turned by a half-turn relative to each other: "
                "the direction of turning is ambiguous; add a keyframe in between or use "
                "pose='fixed'") from None

    # -- evaluation --------------------------------------------------------------------------
    def _needs_kendall(self, what: str) -> None:
        if self.space != "kendall":
            raise InvalidInputError(f"`{what}` exists in the Kendall space only (this morph's "
                                    f"space is {self.space!r})")

    def frame_span(self) -> np.ndarray | None:
        """[1, X_1, ..., X_K] in the Kendall space (see
        :meth:`~morph.morphs.base.KeyframeMorph.frame_span`); None in the deformation space,
        whose per-face rotations leave any fixed span."""
        return super().frame_span() if self.space == "kendall" else None

    def fixed_pose_keyframes(self) -> np.ndarray:
        """The keyframes in the first one's position and orientation, each at its own size:
        :math:`c_0 + s_j P_j O_0` (the frames of ``pose="fixed"`` at the keyframe times).

        Returns
        -------
        ndarray, shape (K, N, 3)
        """
        return (self.centroids[0] + self.sizes[:, None, None] * self.aligned_preshapes
                @ self.orientations[0])

    def shapes(self, ts: ArrayLike) -> np.ndarray:
        """Pre-shapes Z(t) of the frames (centred, unit weighted norm), shape (F, N, 3)."""
        if self.space != "kendall":
            return super().shapes(ts)
        idx, s = segment_index(self.times, self.closed, self.check_ts(ts))
        z = self.segments.coefficients(idx, s)
        return self.segments.vertices(idx, z, np.zeros((len(idx), 3)), np.dtype(float))

    def pose_at(self, ts: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Size (F,), orientation (F, 3, 3) and centroid (F, 3) at each time. In the deformation
        space the size is 1: the stretches carry it."""
        ts = self.check_ts(ts)
        return self._pose(*segment_index(self.times, self.closed, ts))

    def _pose(self, idx: np.ndarray, s: np.ndarray):
        f = len(idx)
        if (self.pose == "interpolate" and self.space != "deformation"
                and use_kernel(self.n_vertices, f)):
            return evaluate_pose(self._pose_tables, idx, s)
        log_size, orientation, centroid = self._pose_evaluators
        size = np.ones(f) if log_size is None else np.exp(log_size.at(idx, s)[:, 0])
        if self.pose == "interpolate":
            return size, orientation.at(idx, s), centroid.at(idx, s)
        return size, np.broadcast_to(self.orientations[0], (f, 3, 3)), np.broadcast_to(
            self.centroids[0], (f, 3))

    @cached_property
    def _pose_evaluators(self) -> tuple:
        """The pose curves in their closed forms (Bernstein sums, quaternion slerps): the same
        points as the curves, with a fraction of their per-call cost."""
        log_size = None if self.space == "deformation" else BernsteinCurve(self.log_size_curve)
        if self.pose != "interpolate":
            return log_size, None, None
        return (log_size, QuaternionCurve(self.orientation_curve),
                BernsteinCurve(self.centroid_curve))

    @cached_property
    def _pose_tables(self) -> PoseTables:
        """The pose curves as arrays for the compiled evaluation of large calls."""
        return PoseTables(*self._pose_evaluators)

    def _compute_frames(self, ts: np.ndarray, dtype: np.dtype) -> np.ndarray:
        idx, s = segment_index(self.times, self.closed, ts)
        size, rot, centre = self._pose(idx, s)
        if self.space == "deformation":
            local = self.deformation.vertices(ts)
            return (centre[:, None, :] + local @ rot).astype(dtype, copy=False)
        b = (self.segments.coefficients(idx, s) @ rot) * size[:, None, None]
        return self.segments.vertices(idx, b, centre, dtype)

    def reference_frames(self, ts: ArrayLike, chunk: int = 8) -> np.ndarray:
        """The frames computed the straightforward way, on full vertex arrays.

        Same curves but no local spans: the shape curve is evaluated with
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
