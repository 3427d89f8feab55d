"""Symmetric positive definite matrices SPD(n) with the log-Euclidean metric.

Why log-Euclidean (Arsigny, Fillard, Pennec & Ayache 2007) rather than affine-invariant: the
matrix logarithm maps SPD(n) isometrically onto the flat space of symmetric matrices, so Exp,
Log, geodesics and transport are closed forms (one batched ``eigh`` each), de Casteljau is the
Euclidean one in log coordinates, and the "optimal" curve is exactly the natural cubic spline of
log S: truly the least-acceleration C1 interpolant for this metric. It is invariant under
similarity (S -> R S R^T) and inversion, and a scaling s I has log S = log(s) I, so sizes are
interpolated geometrically, as the Kendall morph's log-size curve does. The affine-invariant
metric differs only at second order near the identity, where mesh stretches live.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError, NotOnManifoldError
from .base import Manifold

__all__ = ["SPD", "sym_log", "sym_exp"]

#: Relative tolerance on symmetry, and the smallest eigenvalue relative to the largest.
POINT_TOL = 1e-8
MIN_EIGENVALUE = 1e-12


def sym_log(s: np.ndarray) -> np.ndarray:
    """Matrix logarithm of SPD matrices (..., n, n) by a batched symmetric eigendecomposition."""
    lam, q = np.linalg.eigh(s)
    return (q * np.log(lam)[..., None, :]) @ np.swapaxes(q, -1, -2)


def sym_exp(v: np.ndarray) -> np.ndarray:
    """Matrix exponential of symmetric matrices (..., n, n)."""
    lam, q = np.linalg.eigh(v)
    return (q * np.exp(lam)[..., None, :]) @ np.swapaxes(q, -1, -2)


class SPD(Manifold):
    r"""SPD(n) with the log-Euclidean metric; tangent vectors in log coordinates.

    A tangent vector at S is represented by the symmetric matrix V it adds to log S:

    .. math::

        \operatorname{Exp}_S V = \exp(\log S + V), \qquad
        \operatorname{Log}_S T = \log T - \log S, \qquad
        \langle U, V\rangle = \operatorname{tr}(U V), \qquad d(S, T) = \|\log T - \log S\|_F,

    and transport is the identity (the space is flat in these coordinates).

    Parameters
    ----------
    n : int
        Size of the matrices.

    References
    ----------
    V. Arsigny, P. Fillard, X. Pennec, N. Ayache, *Geometric means in a novel vector space
    structure on symmetric positive-definite matrices*, SIAM J. Matrix Anal. Appl. 29 (2007).

    Examples
    --------
    >>> import numpy as np
    >>> from morph.manifolds import SPD
    >>> SPD(2).geodesic(np.eye(2), 4 * np.eye(2), 0.5)
    array([[2., 0.],
           [0., 2.]])
    """

    def __init__(self, n: int):
        if int(n) < 1:
            raise InvalidInputError(f"SPD needs n >= 1, got {n}")
        self.n = int(n)
        self.point_shape = (self.n, self.n)
        self.tangent_shape = (self.n, self.n)
        self.dim = self.n * (self.n + 1) // 2

    def __repr__(self) -> str:
        return f"SPD({self.n})"

    def exp(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        return sym_exp(sym_log(np.asarray(x, dtype=float)) + np.asarray(v, dtype=float))

    def log(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return sym_log(np.asarray(y, dtype=float)) - sym_log(np.asarray(x, dtype=float))

    def geodesic(self, x: np.ndarray, y: np.ndarray, t: float | np.ndarray) -> np.ndarray:
        lx = sym_log(np.asarray(x, dtype=float))
        ly = sym_log(np.asarray(y, dtype=float))
        return sym_exp(lx + self._times_to_point(t) * (ly - lx))

    def transport(self, x: np.ndarray, y: np.ndarray, v: np.ndarray) -> np.ndarray:
        x, y, v = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x, y, v)))
        return v.copy()

    def to_tangent(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The symmetric part of v."""
        v = np.asarray(v, dtype=float)
        return (v + np.swapaxes(v, -1, -2)) / 2

    def check_point(self, x: np.ndarray, name: str = "x") -> np.ndarray:
        """x as float64 SPD matrices; raise :class:`NotOnManifoldError` if not symmetric or not
        positive definite."""
        tol = self._point_tol(x, POINT_TOL)
        x = self._check_shape(x, self.point_shape, name)
        scale = np.abs(x).max(axis=(-2, -1), keepdims=True)
        asym = np.abs(x - np.swapaxes(x, -1, -2)) / np.where(scale > 0, scale, 1.0)
        if np.any(asym > tol):
            raise NotOnManifoldError(f"`{name}` is not symmetric (asymmetry {asym.max():.3g})")
        lam = np.linalg.eigvalsh(x)
        if np.any(lam[..., 0] <= MIN_EIGENVALUE * np.abs(lam[..., -1])):
            raise NotOnManifoldError(f"`{name}` is not positive definite")
        return (x + np.swapaxes(x, -1, -2)) / 2
