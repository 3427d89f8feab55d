"""Vertex blends: the keyframes' vertex positions blended directly, what most tools do.

``"linear"`` is the piecewise linear blend (Blender's shape keys between two keys);
``"vertex-spline"`` the natural (periodic when closed) cubic spline of every vertex position.
Both ignore shape space and pose: a keyframe turned by 180° collapses onto the axis half-way.
They are the baselines the shape-space morph is compared with, and they share its interface.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InvalidInputError
from ..manifolds import Euclidean
from ..types import ArrayLike, MeshLike, Weights
from .base import KeyframeMorph, check_excursion

__all__ = ["VertexBlend", "BLENDS"]

#: The vertex blends, by name.
BLENDS = ("linear", "vertex-spline")
#: Blend weights beyond this (the natural spline's stay below 1.3) mean uneven keyframe times.
MAX_BLEND_WEIGHT = 10.0


class VertexBlend(KeyframeMorph):
    """A blend of the keyframes' vertex positions: frame(t) = sum_j b_j(t) X_j.

    The blend weights b(t) are a curve in R^K through the unit vectors: the hat functions
    (``"linear"``) or the cardinal functions of the natural cubic spline (``"vertex-spline"``),
    so that each vertex follows the corresponding curve through its keyframe positions.

    Parameters
    ----------
    keyframes, faces, times, closed, weights
        As for :class:`~morph.morphs.base.KeyframeMorph` (``weights`` only matter to
        :meth:`shapes`).
    method : {"linear", "vertex-spline"}, default: "linear"
    tension : float, array_like or "auto", default: 0
        ``"vertex-spline"`` only (see :class:`~morph.morphs.base.KeyframeMorph`): 0 keeps the
        baseline the plain natural spline.

    Attributes
    ----------
    blend_curve : PiecewiseBezier
        The blend weights as a curve in R^K.
    """

    def __init__(self, keyframes: Sequence[MeshLike], faces: ArrayLike | None = None, *,
                 times: ArrayLike | None = None, method: str = "linear", closed: bool = False,
                 weights: Weights = "area", tension: float | ArrayLike | str = 0.0):
        if method not in BLENDS:
            raise InvalidInputError(f"`method` must be one of {', '.join(BLENDS)}, got {method!r}")
        self.method = method
        super().__init__(keyframes, faces, times=times, closed=closed, weights=weights,
                         tension=tension)
        k = len(self.keyframes)
        if isinstance(self.tension, str):  # "auto": chosen on the keyframes, not on the blend
            choice = self.vertex_tension(self.keyframes)
            self.tension_choices["vertices"] = choice
            self.tension = np.full(k, choice.tension)
        self.blend_curve = self.curve_through(np.eye(k), Euclidean(k), self._curve_method,
                                             "blend")
        check_excursion(self.blend_curve, lambda w: np.abs(w).max(axis=1), MAX_BLEND_WEIGHT,
                        "a vertex's blend weight", "method 'linear'")

    @property
    def _curve_method(self) -> str:
        return "geodesic" if self.method == "linear" else "optimal"

    def blend_weights(self, ts: ArrayLike) -> np.ndarray:
        """The blend weights b(t), shape (F, K): frame(t) = sum_j b_j(t) X_j
        (:class:`~morph.morphs.protocols.BlendMorph`)."""
        return self.blend_curve(self.check_ts(ts))

    def _compute_frames(self, ts: np.ndarray, dtype: np.dtype) -> np.ndarray:
        """All frames in one GEMM: the blend weights (F, K) times the keyframes (K, 3N)."""
        rows = self.blend_weights(ts).astype(dtype, copy=False)
        return (rows @ self._keyframe_matrix(dtype)).reshape(len(rows), self.n_vertices, 3)

    def _keyframe_matrix(self, dtype: np.dtype) -> np.ndarray:
        """The keyframes as a (K, 3N) matrix in ``dtype`` (cached per dtype)."""
        cache = self.__dict__.setdefault("_keyframe_matrices", {})
        if dtype not in cache:
            cache[dtype] = self.keyframes.reshape(len(self.keyframes), -1).astype(dtype)
        return cache[dtype]

    def reference_frames(self, ts: ArrayLike, chunk: int = 8) -> np.ndarray:
        """The frames computed the straightforward way: a curve in R^(N×3) through the keyframes
        (the oracle for :meth:`frames`)."""
        ts = self.check_ts(ts)
        curve = self.curve_through(self.keyframes, Euclidean(self.n_vertices, 3),
                                   self._curve_method)
        return np.concatenate([curve(ts[i : i + chunk]) for i in range(0, len(ts), chunk)])
