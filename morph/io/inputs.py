"""Shapes as the analysis functions take them: arrays, meshes, mesh files, landmark files.

Every analysis function takes shapes the way :class:`~morph.MeshMorph` takes keyframes: paths
(OBJ/PLY/OFF/glTF), ``trimesh.Trimesh``, ``pyvista.PolyData``, or (k, m) arrays of points
(landmarks, in 2-D or 3-D); or landmark files (TPS, NTS, CSV/TSV: every specimen of each file,
see :mod:`morph.io.landmarks`). The metric is tr(X^T diag(w) Y) with weights w:

- ``weights=None`` (default): lumped vertex areas for meshes (the same default as ``morph
  info`` and ``MeshMorph``, see :func:`~morph.geometry.weights.vertex_weights`), uniform for plain
  point arrays (classical Kendall landmarks);
- ``"area"`` or ``"uniform"``, or an array of k non-negative numbers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InvalidInputError
from ..geometry.weights import vertex_weights
from ..manifolds import KendallShapes
from ..types import Shapes, Weights
from .arrays import as_float_array, is_mesh_like
from .landmarks import Landmarks, is_landmark_file, load_landmarks
from .meshes import load_keyframes

__all__ = ["as_shapes", "shape_space", "landmark_shapes"]


def _points(shape, name: str) -> np.ndarray:
    x = as_float_array(shape, f"`{name}`")
    if x.ndim != 2 or x.shape[1] < 2 or x.shape[0] < 3:
        raise InvalidInputError(f"`{name}` must have shape (k >= 3, m >= 2), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InvalidInputError(f"`{name}` contains NaN or Inf")
    return x


def as_shapes(shapes: Shapes, weights: Weights = None,
              name: str = "shapes") -> tuple[np.ndarray, np.ndarray | None]:
    """Configurations (n, k, m) float64 and the weights to use (None: uniform).

    Meshes and paths are loaded and checked for shared connectivity (the error names the file);
    arrays must all have the same shape. ``name="(a, b)"`` names a pair ``a`` and ``b``.

    Parameters
    ----------
    shapes : sequence of paths, meshes or (k, m) arrays, or Landmarks
        A :class:`~morph.io.landmarks.Landmarks` (or several) is a landmark file read with
        any of the reader's options: ``load_landmarks(path, negative_missing=True)``.
    weights : "area", "uniform", array_like or None, default: None
    name : str, default: "shapes"

    Returns
    -------
    configurations : ndarray, shape (n, k, m)
    weights : ndarray, shape (k,), or None
    """
    if isinstance(shapes, Landmarks):  # a file read with the reader's own options
        shapes = shapes.coords
    if isinstance(shapes, np.ndarray) and shapes.ndim != 3:
        raise InvalidInputError(f"`{name}` must be a sequence of (k, m) configurations")
    items = list(shapes)
    if items and all(isinstance(i, Landmarks) for i in items):
        items = list(np.concatenate([i.coords for i in items]))
    if len(items) == 0:
        raise InvalidInputError(f"`{name}` is empty")
    if any(is_landmark_file(i) for i in items):
        coords, _ = landmark_shapes(items)
        if name == "(a, b)" and len(coords) != 2:
            raise InvalidInputError(
                f"`a` and `b` must be one configuration each; the landmark files hold "
                f"{len(coords)} specimens (use distance_matrix for all pairs)")
        if isinstance(weights, str) and weights != "uniform":
            raise InvalidInputError(f"`weights={weights!r}` needs meshes (faces); landmark "
                                    "files hold points")
        return coords, None if isinstance(weights, str) else weights
    if any(is_mesh_like(i) for i in items):
        vertices, faces = load_keyframes(items)
        return np.stack(vertices), vertex_weights(vertices, faces,
                                                  "area" if weights is None else weights)
    pair = name == "(a, b)"
    labels = ["a", "b"] if pair else [f"{name}[{i}]" for i in range(len(items))]
    xs = [_points(s, label) for s, label in zip(items, labels, strict=True)]
    for i, x in enumerate(xs[1:], start=1):
        if x.shape != xs[0].shape:
            if pair:
                raise InvalidInputError(
                    f"`a` and `b` must have the same shape, got {xs[0].shape}, {x.shape}")
            raise InvalidInputError(
                f"`{labels[i]}` has shape {x.shape}, expected {xs[0].shape} like `{labels[0]}`")
    if isinstance(weights, str):
        if weights != "uniform":
            raise InvalidInputError(
                f"`weights={weights!r}` needs meshes (faces); these shapes are point arrays")
        weights = None
    return np.stack(xs), weights


def landmark_shapes(paths, **reader) -> tuple[np.ndarray, list[str]]:
    """The configurations of one or more landmark files, concatenated, and a label for each
    (``file:id``).

    Parameters
    ----------
    paths : sequence of paths
        TPS, NTS, CSV or TSV files (:func:`~morph.io.landmarks.load_landmarks`) with the same
        number of landmarks and dimension.
    **reader
        ``curves``, ``negative_missing``, ``dim``: the reader's options, for every file.

    Returns
    -------
    coords : ndarray, shape (n, k, d)
    labels : list of str
    """
    paths = list(paths)
    if not all(is_landmark_file(p) for p in paths):
        bad = next(p for p in paths if not is_landmark_file(p))
        raise InvalidInputError(f"{bad}: landmark files and meshes cannot be mixed")
    sets = [load_landmarks(p, **reader) for p in paths]
    for p, lm in zip(paths[1:], sets[1:], strict=True):
        if lm.coords.shape[1:] != sets[0].coords.shape[1:]:
            raise InvalidInputError(
                f"{Path(p).name}: {lm.coords.shape[1]} landmarks in {lm.dim}-D, expected "
                f"{sets[0].coords.shape[1]} in {sets[0].dim}-D as in {Path(paths[0]).name}")
    labels = [f"{Path(p).name}:{i}" if len(paths) > 1 else i
              for p, lm in zip(paths, sets, strict=True) for i in lm.ids]
    return np.concatenate([lm.coords for lm in sets]), labels


def shape_space(xs: np.ndarray, weights) -> KendallShapes:
    """The Kendall space of configurations like ``xs`` (..., k, m) with these weights.

    Parameters
    ----------
    xs : ndarray, shape (..., k, m)
    weights : ndarray, shape (k,), or None
        None: uniform.

    Returns
    -------
    KendallShapes
    """
    return KendallShapes(xs.shape[-2], ambient_dim=xs.shape[-1], weights=weights)
