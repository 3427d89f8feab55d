"""Vertex weights of the shape metric: lumped surface areas (default) or uniform."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError

__all__ = ["vertex_weights", "vertex_areas"]

#: Vertices with no area (unreferenced by any face) get this fraction of the mean weight, so that
#: they still follow the morph instead of making the metric degenerate.
MIN_WEIGHT_FRACTION = 1e-6


def vertex_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Lumped (Voronoi) vertex areas: the diagonal of libigl's mass matrix, shape (N,)."""
    import igl

    m = igl.massmatrix(np.ascontiguousarray(vertices, dtype=float),
                       np.ascontiguousarray(faces, dtype=np.int64), igl.MASSMATRIX_TYPE_VORONOI)
    return np.asarray(m.diagonal(), dtype=float)


def vertex_weights(keyframes: list[np.ndarray], faces: np.ndarray, weights="area") -> np.ndarray:
    r"""One fixed weight vector for all keyframes, normalised to sum to 1.

    ``"area"``: each keyframe's lumped vertex areas :math:`a^{(j)}` (libigl's Voronoi mass
    matrix) divided by its total area, then averaged over the keyframes,
    :math:`w = \frac1K \sum_j a^{(j)} / \sum_i a^{(j)}_i`. Normalising first makes w independent of
    the keyframes' sizes (so the morph is similarity-equivariant), and averaging makes it
    independent of their order. ``"uniform"``: all equal (classical Kendall landmarks). An array of
    N positive numbers is used as given (normalised).

    With area weights the shape metric discretises the L2 metric on the surface: the result does
    not depend on how densely a region is meshed.
    """
    n = len(keyframes[0])
    if isinstance(weights, str):
        if weights == "uniform":
            w = np.ones(n)
        elif weights == "area":
            w = np.zeros(n)
            for v in keyframes:
                a = vertex_areas(v, faces)
                w += a / a.sum()
        else:
            raise InvalidInputError(
                f"`weights` must be 'area', 'uniform' or an array, got {weights!r}")
    else:
        w = np.asarray(weights, dtype=float).reshape(-1)
        if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
            raise InvalidInputError(
                f"`weights` must be {n} finite non-negative numbers, not all zero")
    w = w / w.sum()
    return np.maximum(w, MIN_WEIGHT_FRACTION / n)
