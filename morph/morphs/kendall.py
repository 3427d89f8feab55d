"""Mesh morphing in Kendall shape space: keyframes in, C1 world-space frames out.

A frame is

    X(t) = c(t) + s(t) · Z(t) · O(t)

with c the weighted centroid (a C1 curve in R^3), s the size (a C1 curve of log s), O an SO(3)
curve, and Z(t) a pre-shape on the C1 shape curve. All four are built by
:func:`morph.interpolate` with the same method, through the keyframes' values.

The gauge: the shape curve is defined only up to rotation, and geodesic
de Casteljau with an alignment at each step ends a segment on the next keyframe turned by some
rotation. So the keyframe pre-shapes are first aligned in sequence (each onto the previous one),
which gives the SO(3) keyframes O_j (the rotation back to each keyframe's world orientation), and
every point of the shape curve is turned onto a *reference curve*: the Euclidean cubic spline of
the aligned pre-shapes (no alignment inside). At a keyframe time that returns the aligned keyframe
exactly; in between it is C1 because both curves are.

:class:`KendallMorph` is this morph; ``MeshMorph(..., space="kendall")`` makes one. The
curves are built on full (N, 3) pre-shapes, each knot velocity from a bounded band of
neighbouring keyframes (:func:`~morph.curves.velocities.development_counts`): linear in K and N.
Evaluation: every point of a segment lies in the span of that segment's control points, so each
segment is evaluated on 12 × 3 coefficients with a 12 × 12 Gram and its frames are its
(N × 13) basis times them, one GEMM per segment (:class:`~morph.morphs.segments.SegmentSpans`):
the cost of a frame does not depend on K. :meth:`KendallMorph.reference_frames` is
the straightforward evaluation on full vertex arrays; the tests check that both agree.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from ..curves import PiecewiseBezier, segment_index
from ..errors import CutLocusError, KeyframeError
from ..manifolds import Euclidean, KendallShapes
from ..types import ArrayLike
from .base import check_excursion
from .pose import MAX_EXCURSION, WARN_EXCURSION_SIZE, PosedMorph
from .segments import SegmentSpans

__all__ = ["KendallMorph", "gauge_curves"]


def gauge_curves(space: KendallShapes, aligned: np.ndarray, curve_through, method: str
                 ) -> tuple[PiecewiseBezier, PiecewiseBezier]:
    """The shape curve through the sequentially aligned pre-shapes in ``space``, and the
    gauge reference through the same pre-shapes in the flat space of their arrays: the C1 curve
    the shape curve's points are turned onto (the module docstring). The reference is the
    cubic of method "optimal" unless the shape curve is piecewise geodesic.

    Parameters
    ----------
    space : KendallShapes
    aligned : ndarray, shape (K, k, d)
    curve_through : callable
        ``curve_through(points, manifold, method, name)``: the C1 curve at the keyframe
        times.
    method : str

    Returns
    -------
    shape, reference : PiecewiseBezier

    Raises
    ------
    KeyframeError
        Consecutive shapes at the maximal distance (no unique geodesic).
    """
    try:
        shape = curve_through(aligned, space, method, "shape")
    except CutLocusError:
        raise KeyframeError(
            "two consecutive keyframes are at the maximal shape distance, where the "
            "shape-space geodesic is not unique; add a keyframe in between") from None
    reference = curve_through(aligned, Euclidean(*aligned.shape[1:]),
                              "geodesic" if method == "geodesic" else "optimal", "gauge")
    return shape, reference


class KendallMorph(PosedMorph):
    """A C1 morph between keyframe meshes in Kendall shape space (see the module docstring).

    Parameters
    ----------
    keyframes : sequence
        Paths, trimesh / pyvista meshes or (N, 3) vertex arrays (see
        :func:`~morph.io.load_keyframes`).
    faces : array_like, shape (M, 3), optional
        Needed when the keyframes are plain arrays.
    times : array_like, optional
        Keyframe times, strictly increasing, default 0, 1, ..., K - 1 (closed: K + 1 entries,
        the last being the time of return to the first keyframe).
    method : {"optimal", "alpha", "geodesic"}, default: "optimal"
        The curve method (see :func:`morph.interpolate`).
    closed : bool, default: False
    weights : "area", "uniform" or array_like, default: "area"
        Vertex weights of the shape metric (see :func:`~morph.geometry.vertex_weights`).
    pose : {"interpolate", "fixed"}, default: "interpolate"

    Attributes
    ----------
    segments : SegmentSpans
        The shape curve and its gauge reference, segment by segment on local spans.
    shape_curve : PiecewiseBezier
        The C1 curve in shape space on (N, 3) pre-shapes (before the gauge fix).
    log_size_curve, centroid_curve, orientation_curve : PiecewiseBezier
        The pose curves (the last two only with pose="interpolate").
    """

    space = "kendall"

    def _build_shape(self) -> None:
        """The Kendall space's curves: the shape curve and its gauge reference (kept segment
        by segment on local spans, :class:`~morph.morphs.segments.SegmentSpans`), and the
        log-size curve."""
        full = KendallShapes(self.n_vertices, weights=self.weights)
        shape, reference = gauge_curves(full, self.aligned_preshapes, self.curve_through,
                                        self.method)
        self.segments = SegmentSpans(shape, reference, self.weights)
        self.log_size_curve = self.curve_through(np.log(self.sizes)[:, None], Euclidean(1),
                                                 name="size")
        lo, hi = np.log(self.sizes.min()), np.log(self.sizes.max())
        self.excursion_warnings.append(check_excursion(
            self.log_size_curve,
            lambda x: np.exp(np.maximum(x[:, 0] - hi, lo - x[:, 0])), MAX_EXCURSION,
            "the size (relative to the keyframes' range)", "method 'geodesic'",
            warn_at=WARN_EXCURSION_SIZE))

    @cached_property
    def shape_curve(self) -> PiecewiseBezier:
        """The C1 curve in shape space on (N, 3) pre-shapes (before the gauge fix: see
        :meth:`shapes` for the gauge-fixed ones)."""
        seg = self.segments
        return PiecewiseBezier(KendallShapes(self.n_vertices, weights=self.weights), seg.times,
                               [seg.control_points(k) for k in range(len(seg.bases))],
                               closed=self.closed, method=self.method)

    def frame_span(self) -> np.ndarray:
        """Columns (N, 3K + 1) whose span holds every coordinate column of every frame,
        [1, X_1, ..., X_K]: the frames are combinations of the keyframes turned by rotations,
        plus offsets (:class:`~morph.morphs.protocols.SpanMorph`)."""
        n = self.n_vertices
        return np.concatenate([np.ones((n, 1)),
                               self.keyframes.transpose(1, 0, 2).reshape(n, -1)], axis=1)

    def shapes(self, ts: ArrayLike) -> np.ndarray:
        """Pre-shapes Z(t) of the frames (centred, unit weighted norm), shape (F, N, 3)."""
        idx, s = segment_index(self.times, self.closed, self.check_ts(ts))
        z = self.segments.coefficients(idx, s)
        return self.segments.vertices(idx, z, np.zeros((len(idx), 3)), np.dtype(float))

    def _compute_frames(self, ts: np.ndarray, dtype: np.dtype) -> np.ndarray:
        idx, s = segment_index(self.times, self.closed, ts)
        size, rot, centre = self._pose(idx, s)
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
        ts = self.check_ts(ts)
        n = self.n_vertices
        full = KendallShapes(n, weights=self.weights)
        shape, reference = gauge_curves(full, self.aligned_preshapes, self.curve_through,
                                        self.method)
        out = np.empty((len(ts), n, 3))
        for i in range(0, len(ts), chunk):
            part = ts[i : i + chunk]
            z = shape(part)
            r, _ = full.kabsch(z, reference(part))
            size, rot, centre = self.pose_at(part)
            out[i : i + chunk] = centre[:, None, :] + size[:, None, None] * (z @ r @ rot)
        return out
