"""Alignment of one configuration onto another by the optimal similarity."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..io.inputs import as_shapes, shape_space
from ..types import ArrayLike, MeshLike, Shapes, Weights

__all__ = ["align", "Similarity", "consecutive_turns"]


@dataclass(frozen=True)
class Similarity:
    """x -> scale * x @ rotation + translation (rotation proper, row-vector convention).

    Attributes
    ----------
    rotation : ndarray, shape (m, m)
    scale : float
    translation : ndarray, shape (m,)
    """

    rotation: np.ndarray
    scale: float
    translation: np.ndarray

    def apply(self, x: ArrayLike) -> np.ndarray:
        """The transformed points, scale * x @ rotation + translation."""
        return self.scale * np.asarray(x, dtype=float) @ self.rotation + self.translation

    def as_matrix(self) -> np.ndarray:
        """4x4 homogeneous matrix acting on column vectors."""
        d = len(self.translation)
        h = np.eye(d + 1)
        h[:d, :d] = self.scale * self.rotation.T
        h[:d, d] = self.translation
        return h


def align(a: MeshLike, b: MeshLike, *, weights: Weights = None,
          scale: bool = True) -> tuple[np.ndarray, Similarity]:
    """Move configuration a onto b by the optimal similarity (weighted least squares).

    Rotation: weighted Kabsch, proper only; scale (if ``scale``):
    tr(R^T A0^T W B0) / ||A0||_W^2; translation: matches the weighted centroids.

    Parameters
    ----------
    a, b : path, mesh or array_like, shape (k, m)
        The configuration to move and the one to move it onto.
    weights : "area", "uniform", array_like or None, default: None
        See :mod:`morph.io.inputs`.
    scale : bool, default: True
        Also fit the scale (else rotation and translation only).

    Returns
    -------
    aligned : ndarray, shape (k, dim)
        a moved onto b.
    transform : Similarity
        with ``transform.apply(a) == aligned``.
    """
    xs, w = as_shapes([a, b], weights, "(a, b)")
    x, y = xs
    m = shape_space(xs, w)
    ca, cb = m.centroid(x), m.centroid(y)
    x0, y0 = x - ca, y - cb
    r, s = m.kabsch(x0, y0)
    norm2 = m.inner(x0, x0, x0)
    if norm2 <= 0:
        raise InvalidInputError("`a` is degenerate: all its points coincide")
    c = float(s.sum() / norm2) if scale else 1.0
    t = Similarity(r, c, cb - c * ca @ r)
    return t.apply(x), t


def consecutive_turns(shapes: Shapes, *, weights: Weights = None) -> np.ndarray:
    """The angle of the rotation that best turns each shape onto the next (weighted Kabsch of
    their pre-shapes, rotations only), in degrees.

    Parameters
    ----------
    shapes : sequence of paths, meshes or (k, m) arrays, m = 2 or 3
    weights : "area", "uniform", array_like or None, default: None
        See :mod:`morph.io.inputs`.

    Returns
    -------
    ndarray, shape (n - 1,)
        In [0, 180].

    Examples
    --------
    >>> import numpy as np
    >>> x = np.array([[0., 0], [1, 0], [0, 2]])
    >>> turn = np.array([[0., -1], [1, 0]])  # a quarter turn
    >>> consecutive_turns([x, x @ turn]).round(6)
    array([90.])
    """
    from scipy.spatial.transform import Rotation

    xs, w = as_shapes(shapes, weights)
    space = shape_space(xs, w)
    z = space.project(xs)
    r, _ = space.kabsch(z[:-1], z[1:])
    if r.shape[-1] == 2:
        return np.degrees(np.abs(np.arctan2(r[:, 0, 1], r[:, 0, 0])))
    return np.degrees(Rotation.from_matrix(r).magnitude())
