"""Alignment of one configuration onto another by the optimal similarity."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..types import ArrayLike, MeshLike, Weights
from .inputs import as_shapes, shape_space

__all__ = ["align", "Similarity"]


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
        See :mod:`morph.analysis.inputs`.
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
