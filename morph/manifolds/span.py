"""Kendall shapes in the span of a few configurations: coefficients and a Gram matrix.

Every point that Exp, Log, weighted Kabsch, transport and geodesic de Casteljau produce from
keyframe pre-shapes P_1..P_K (each N×3) is of the form X = sum_j P_j A_j with 3×3 matrices A_j
(a great-circle step is a linear combination; an alignment multiplies every A_j by one rotation).
So a pre-shape can be stored as its (3K, 3) coefficient array A, and every weighted product needs
only the Gram matrix G = [P_j^T M P_l] (3K × 3K, computed once):

    <X, Y>_M = tr(A^T G B),        X^T M Y = A^T G B.

:class:`KeyframeSpan` is :class:`~morph.manifolds.KendallShapes` with exactly these two products
swapped in, so the generic interpolation code runs on it unchanged, each step costing O(K^2)
instead of O(N); the Kendall morph uses it on each segment's own control points
(:mod:`morph.morphs.segments`).
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError, NotOnManifoldError
from .kendall import POINT_TOL, KendallShapes

__all__ = ["KeyframeSpan"]


class KeyframeSpan(KendallShapes):
    """Pre-shapes X = sum_j P_j A_j, stored as coefficient arrays A of shape (3K, 3).

    Parameters
    ----------
    keyframes : ndarray, shape (K, N, m)
        The keyframe pre-shapes P_j (centred, unit weighted norm).
    weights : ndarray, shape (N,)

    Attributes
    ----------
    keyframe_matrix : ndarray, shape (N, mK)
        P = [P_1 ... P_K]: the vertices of a point A are ``keyframe_matrix @ A``.
    gram : ndarray, shape (mK, mK)
        P^T M P.
    n_keyframes, n_vertices, ambient_dim : int

    Notes
    -----
    The keyframe P_j itself is the coefficient array with an identity block at rows
    3j..3j+2 (see :meth:`keyframe`). Points are never projected from configurations: they are
    built by the manifold operations from the keyframes, which keeps them centred and in the span.
    """

    def __init__(self, keyframes: np.ndarray, weights: np.ndarray):
        keyframes = np.asarray(keyframes, dtype=float)
        kf, n, d = keyframes.shape
        self.keyframe_matrix = np.ascontiguousarray(keyframes.transpose(1, 0, 2).reshape(n, kf * d))
        p = self.keyframe_matrix
        self.gram = p.T @ (np.asarray(weights)[:, None] * p)
        self.weights = np.asarray(weights, dtype=float)
        self.n_vertices = n
        self._set_shapes(kf, d)
        self.dim = d * n - d - 1 - d * (d - 1) // 2

    def _set_shapes(self, kf: int, d: int) -> None:
        self.n_keyframes, self.ambient_dim = kf, d
        self.point_shape = (kf * d, d)
        self.tangent_shape = (kf * d, d)

    @classmethod
    def from_gram(cls, gram: np.ndarray, ambient_dim: int = 3) -> KeyframeSpan:
        """The span given only its Gram matrix P^T M P, shape (..., mK, mK): no vertices (so no
        :meth:`vertices`), and leading axes give a *batch* of spans, one per batch item of the
        points (a curve segment each, as in :mod:`morph.morphs.segments`)."""
        self = cls.__new__(cls)
        self.gram = np.asarray(gram, dtype=float)
        self.keyframe_matrix = None
        self.weights = None
        self.n_vertices = None
        self._set_shapes(self.gram.shape[-1] // ambient_dim, ambient_dim)
        self.dim = None
        return self

    def __repr__(self) -> str:
        if self.keyframe_matrix is None:
            return f"KeyframeSpan({self.n_keyframes} keyframes, from a Gram matrix)"
        return f"KeyframeSpan({self.n_keyframes} keyframes, {self.n_vertices} vertices)"

    def keyframe(self, j: int) -> np.ndarray:
        """Coefficients of keyframe j, shape (3K, 3)."""
        a = np.zeros(self.point_shape)
        a[j * self.ambient_dim : (j + 1) * self.ambient_dim] = np.eye(self.ambient_dim)
        return a

    def vertices(self, a: np.ndarray) -> np.ndarray:
        """The (..., N, dim) configurations of coefficient arrays (..., 3K, dim)."""
        if self.keyframe_matrix is None:
            raise InvalidInputError("this KeyframeSpan was made from a Gram matrix: no vertices")
        return np.matmul(self.keyframe_matrix, a)

    # Matrix products (BLAS) rather than einsum: tr(U^T G V) and A^T G B, with G V first.
    def inner(self, x: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.sum(np.asarray(u) * (self.gram @ np.asarray(v)), axis=(-2, -1))

    def cross(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.swapaxes(np.asarray(a), -1, -2) @ (self.gram @ np.asarray(b))

    def centroid(self, x: np.ndarray) -> np.ndarray:
        # Every combination of centred keyframes is centred.
        x = np.asarray(x)
        return np.zeros(x.shape[:-2] + (self.ambient_dim,))

    def project(self, x: np.ndarray) -> np.ndarray:
        raise InvalidInputError("KeyframeSpan points are built from its keyframes, not projected")

    def check_point(self, x: np.ndarray, name: str = "x") -> np.ndarray:
        tol = self._point_tol(x, POINT_TOL)
        x = self._check_shape(x, self.point_shape, name)
        n = np.sqrt(self.inner(x, x, x))
        if np.any(np.abs(n - 1.0) > tol):
            raise NotOnManifoldError(f"`{name}` is not a unit pre-shape of {self!r}")
        return x
