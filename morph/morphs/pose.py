"""What every mesh morph shares: the keyframes' pose (centroid, size, orientation) taken out,
and C1 curves through it.

Keyframe j is c_j + s_j P_j O_j: its weighted centroid c_j, centroid size s_j, world rotation
O_j and a pre-shape P_j aligned onto the previous keyframe's (:func:`align_in_sequence`). A
frame puts a shape back at c(t), s(t), O(t), each a C1 curve through the keyframes' values
(R^3, log s in R, SO(3)) built with the morph's method, or keeps the first keyframe's pose
(``pose="fixed"``). The spaces (:class:`~morph.morphs.kendall.KendallMorph`,
:class:`~morph.morphs.deformation_morph.DeformationMorph`) provide the shape.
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

__all__ = ["PosedMorph", "POSES", "align_in_sequence", "MAX_EXCURSION"]

POSES = ("interpolate", "fixed")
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


class PosedMorph(KeyframeMorph):
    """The pose part of a mesh morph (see the module docstring); a space's class adds the
    shape by :meth:`_build_shape` and :meth:`_compute_frames`.

    Parameters
    ----------
    keyframes, faces, times, closed, weights
        See :class:`~morph.morphs.base.KeyframeMorph`.
    method : {"optimal", "alpha", "geodesic"}, default: "optimal"
    pose : {"interpolate", "fixed"}, default: "interpolate"
    tension : float, array_like or "auto", default: 0
        See :class:`~morph.morphs.base.KeyframeMorph`.

    Attributes
    ----------
    centroids, sizes, orientations, aligned_preshapes : ndarray
        The keyframes' weighted centroids (K, 3), sizes (K,), world rotations O_j (K, 3, 3) and
        sequentially aligned pre-shapes (K, N, 3): keyframe j = c_j + s_j P_j O_j.
    log_size_curve : PiecewiseBezier or None
        None where the shape carries the size.
    centroid_curve, orientation_curve : PiecewiseBezier
        With pose="interpolate" only.
    """

    #: The space's name (MeshMorph's ``space=``).
    space: str = ""
    #: Why this space: "asked for", or what ``space="auto"`` chose it by (set by MeshMorph).
    space_reason: str = ""

    def __init__(self, keyframes: Sequence[MeshLike], faces: ArrayLike | None = None, *,
                 times: ArrayLike | None = None, method: str = "optimal", closed: bool = False,
                 weights: Weights = "area", pose: str = "interpolate",
                 tension: float | ArrayLike | str = 0.0):
        if method not in METHODS:
            raise InvalidInputError(
                f"`method` must be one of {', '.join(METHODS)}, got {method!r} (the vertex "
                "blends 'linear' and 'vertex-spline' are VertexBlend)")
        if pose not in POSES:
            raise InvalidInputError(f"`pose` must be one of {', '.join(POSES)}, got {pose!r}")
        self.method = method  # before the tension is chosen
        super().__init__(keyframes, faces, times=times, closed=closed, weights=weights,
                         tension=tension)
        self.pose = pose
        full = KendallShapes(self.n_vertices, weights=self.weights)
        self.centroids = full.centroid(self.keyframes)
        centred = self.keyframes - self.centroids[:, None, :]
        self.sizes = full.centroid_size(centred)
        aligned, self.orientations = align_in_sequence(centred / self.sizes[:, None, None], full)
        self.aligned_preshapes = aligned
        self.log_size_curve: PiecewiseBezier | None = None
        self.excursion_warnings: list[str | None] = []
        self._build_shape()
        if self.pose == "interpolate":
            self._build_pose_curves()
        warn_input(self.excursion_warnings)  # after every check passed: no warning, then error

    def _build_shape(self) -> None:  # pragma: no cover - interface
        """Build the space's curves (from ``aligned_preshapes``, ``sizes``)."""
        raise NotImplementedError

    def _build_pose_curves(self) -> None:
        """C1 curves of the keyframes' centroids (R^3) and orientations (SO(3))."""
        self.centroid_curve = self.curve_through(self.centroids, Euclidean(3), name="position")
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
            self.orientation_curve = self.curve_through(self.orientations, SO3(),
                                                        name="orientation")
        except CutLocusError:
            raise KeyframeError(
                "two consecutive keyframes are turned by a half-turn relative to each other: "
                "the direction of turning is ambiguous; add a keyframe in between or use "
                "pose='fixed'") from None

    def fixed_pose_keyframes(self) -> np.ndarray:
        """The keyframes in the first one's position and orientation, each at its own size:
        :math:`c_0 + s_j P_j O_0` (the frames of ``pose="fixed"`` at the keyframe times).

        Returns
        -------
        ndarray, shape (K, N, 3)
        """
        return (self.centroids[0] + self.sizes[:, None, None] * self.aligned_preshapes
                @ self.orientations[0])

    def pose_at(self, ts: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Size (F,), orientation (F, 3, 3) and centroid (F, 3) at each time (the size is 1
        where the shape carries it, as in the deformation space)."""
        ts = self.check_ts(ts)
        return self._pose(*segment_index(self.times, self.closed, ts))

    def _pose(self, idx: np.ndarray, s: np.ndarray):
        f = len(idx)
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
        log_size = None if self.log_size_curve is None else BernsteinCurve(self.log_size_curve)
        if self.pose != "interpolate":
            return log_size, None, None
        return (log_size, QuaternionCurve(self.orientation_curve),
                BernsteinCurve(self.centroid_curve))

    def __repr__(self) -> str:
        k, n, _ = self.keyframes.shape
        return (f"MeshMorph({k} keyframes, {n} vertices, method={self.method!r}, "
                f"space={self.space!r}, pose={self.pose!r}{', closed' if self.closed else ''})")
