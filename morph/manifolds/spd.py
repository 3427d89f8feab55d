"""Symmetric positive definite matrices SPD(n): the log-Euclidean metric, or the flat one.

Two metrics, both flat, both with closed-form Exp, Log, geodesics and transport:

``"log-euclidean"`` (default; Arsigny, Fillard, Pennec & Ayache 2007)
    The matrix logarithm maps SPD(n) isometrically onto the symmetric matrices: complete (every
    geodesic stays positive definite), invariant under similarity S -> R S R^T and inversion,
    and a scaling s I has log S = log(s) I, so scales are interpolated geometrically. Chosen over
    the affine-invariant metric because everything is one batched ``eigh`` and the "optimal"
    curve is exactly the natural cubic spline of log S (the affine-invariant metric is curved,
    and agrees to second order near the identity anyway).
``"euclidean"``
    The Frobenius metric of the symmetric matrices restricted to the cone: geodesics are
    straight segments (which stay positive definite, the cone being convex), Exp_S V = S + V.
    The mesh morph's deformation space uses it for the per-face stretches: measured on tubes
    bent by 90-144°, it keeps the in-betweens' edge lengths within 0.1-0.6% of the keyframes'
    blend where the log-Euclidean metric, whose geometric means shorten compressed edges, is off
    by 0.6-3.9% (benchmarks/RESULTS.md). A C1 curve of control points outside the cone can
    leave it: the morph checks its control points.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError, NotOnManifoldError
from .base import Manifold

__all__ = ["SPD", "positive_definite", "sym_log", "sym_exp"]

METRICS = ("log-euclidean", "euclidean")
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


def positive_definite(b: np.ndarray, margin: np.ndarray | float = 0.0) -> np.ndarray:
    """Whether each symmetric matrix has its smallest eigenvalue above ``margin``, shape
    (...): B - margin I positive definite. For 3×3 matrices by Sylvester's criterion (its
    three leading minors positive) in closed form, several times cheaper than a batched
    eigvalsh; other sizes by eigvalsh."""
    b = np.asarray(b, dtype=float)
    m = np.asarray(margin, dtype=float)
    if b.shape[-2:] != (3, 3):
        return np.linalg.eigvalsh(b)[..., 0] > m
    a00, a11, a22 = b[..., 0, 0] - m, b[..., 1, 1] - m, b[..., 2, 2] - m
    a01, a02, a12 = b[..., 0, 1], b[..., 0, 2], b[..., 1, 2]
    d2 = a00 * a11 - a01 * a01
    d3 = a00 * (a11 * a22 - a12 * a12) - a01 * (a01 * a22 - a12 * a02) + a02 * (
        a01 * a12 - a11 * a02)
    return (a00 > 0) & (d2 > 0) & (d3 > 0)


class SPD(Manifold):
    r"""SPD(n) with the log-Euclidean (default) or the Euclidean metric.

    Log-Euclidean: a tangent vector at S is represented by the symmetric matrix V it adds to
    log S:

    .. math::

        \operatorname{Exp}_S V = \exp(\log S + V), \qquad
        \operatorname{Log}_S T = \log T - \log S, \qquad
        \langle U, V\rangle = \operatorname{tr}(U V), \qquad d(S, T) = \|\log T - \log S\|_F,

    and transport is the identity (the space is flat in these coordinates). Euclidean:
    Exp_S V = S + V, Log_S T = T - S, the Frobenius inner product, transport the identity.

    Parameters
    ----------
    n : int
        Size of the matrices.
    metric : {"log-euclidean", "euclidean"}, default: "log-euclidean"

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

    flat = True

    def __init__(self, n: int, metric: str = "log-euclidean"):
        if int(n) < 1:
            raise InvalidInputError(f"SPD needs n >= 1, got {n}")
        if metric not in METRICS:
            raise InvalidInputError(f"`metric` must be one of {', '.join(METRICS)}, got "
                                    f"{metric!r}")
        self.n, self.metric = int(n), metric
        self._euclidean = metric == "euclidean"
        self.point_shape = (self.n, self.n)
        self.tangent_shape = (self.n, self.n)
        self.dim = self.n * (self.n + 1) // 2

    def __repr__(self) -> str:
        return f"SPD({self.n})" if not self._euclidean else f"SPD({self.n}, metric='euclidean')"

    def exp(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        if self._euclidean:
            return np.asarray(x, dtype=float) + np.asarray(v, dtype=float)
        return sym_exp(sym_log(np.asarray(x, dtype=float)) + np.asarray(v, dtype=float))

    def log(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        if self._euclidean:
            return np.asarray(y, dtype=float) - np.asarray(x, dtype=float)
        return sym_log(np.asarray(y, dtype=float)) - sym_log(np.asarray(x, dtype=float))

    def geodesic(self, x: np.ndarray, y: np.ndarray, t: float | np.ndarray) -> np.ndarray:
        if self._euclidean:
            x = np.asarray(x, dtype=float)
            return x + self._times_to_point(t) * (np.asarray(y, dtype=float) - x)
        lx = sym_log(np.asarray(x, dtype=float))
        ly = sym_log(np.asarray(y, dtype=float))
        return sym_exp(lx + self._times_to_point(t) * (ly - lx))

    def transport(self, x: np.ndarray, y: np.ndarray, v: np.ndarray,
                  direction: np.ndarray | None = None) -> np.ndarray:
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
        # lambda_min > MIN_EIGENVALUE ||x||_F (>= MIN_EIGENVALUE lambda_max)
        frobenius = np.sqrt(np.einsum("...ij,...ij->...", x, x))
        if not np.all(positive_definite((x + np.swapaxes(x, -1, -2)) / 2,
                                        MIN_EIGENVALUE * frobenius)):
            raise NotOnManifoldError(f"`{name}` is not positive definite")
        return (x + np.swapaxes(x, -1, -2)) / 2
