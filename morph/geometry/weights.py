"""Vertex weights of the shape metric: lumped surface areas (default) or uniform."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..types import Weights

__all__ = ["vertex_weights", "vertex_areas"]

#: Vertices with no area (unreferenced by any face) get this fraction of the mean weight, so that
#: they still follow the morph instead of making the metric degenerate.
MIN_WEIGHT_FRACTION = 1e-6


def vertex_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Lumped (Voronoi) vertex areas: the diagonal of libigl's mass matrix, shape (N,).

    Faces of zero area (a repeated vertex index, collapsed triangles, common after decimation)
    add nothing, and vertices that no face uses get 0. The mesh is scaled to unit size first
    (areas are then scaled back), so that tiny or huge coordinates neither under- nor overflow.

    Parameters
    ----------
    vertices : ndarray, shape (N, 3)
    faces : ndarray, shape (M, 3)

    Returns
    -------
    ndarray, shape (N,)
    """
    areas, scale = _unit_areas(vertices, faces)
    return areas * scale**2


def _unit_areas(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, float]:
    """Vertex areas of the mesh scaled by 1/scale (centred, largest coordinate 1), and scale."""
    import igl

    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    scale = float(np.abs(v - v.mean(axis=0)).max()) or 1.0
    v = (v - v.mean(axis=0)) / scale
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    double_area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    keep = double_area > 1e-14 * max(float(double_area.max(initial=0.0)), 1e-300)
    areas = np.zeros(len(v))
    if np.any(keep):
        m = igl.massmatrix(np.ascontiguousarray(v), np.ascontiguousarray(f[keep]),
                           igl.MASSMATRIX_TYPE_VORONOI)
        d = np.asarray(m.diagonal(), dtype=float)
        areas[: len(d)] = d  # libigl sizes the matrix by the largest index used
    return np.nan_to_num(areas, nan=0.0, posinf=0.0, neginf=0.0), scale


def vertex_weights(keyframes: list[np.ndarray], faces: np.ndarray,
                   weights: Weights = "area") -> np.ndarray:
    r"""One fixed weight vector for all keyframes, normalised to sum to 1.

    ``"area"``: each keyframe's lumped vertex areas :math:`a^{(j)}` (libigl's Voronoi mass
    matrix) divided by its total area, then averaged over the keyframes,
    :math:`w = \frac1K \sum_j a^{(j)} / \sum_i a^{(j)}_i`. Normalising first makes w independent of
    the keyframes' sizes (so the morph is similarity-equivariant), and averaging makes it
    independent of their order. ``"uniform"``: all equal (classical Kendall landmarks). An array of
    N positive numbers is used as given (normalised).

    With area weights the shape metric discretises the L2 metric on the surface: the result does
    not depend on how densely a region is meshed.

    Parameters
    ----------
    keyframes : list of ndarray, each (N, 3)
    faces : ndarray, shape (M, 3)
    weights : "area", "uniform" or array_like, default: "area"

    Returns
    -------
    ndarray, shape (N,)
        Positive, summing to 1 (vertices with no area get a tiny floor weight).
    """
    n = len(keyframes[0])
    if isinstance(weights, str):
        if weights == "uniform":
            w = np.ones(n)
        elif weights == "area":
            w = np.zeros(n)
            for j, v in enumerate(keyframes):
                a, _ = _unit_areas(v, faces)
                total = a.sum()
                if not total > 0:
                    raise InvalidInputError(
                        f"keyframe {j}: every face has zero area; use weights='uniform'")
                w += a / total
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
