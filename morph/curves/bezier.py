"""Bézier curves on manifolds, evaluated by the geodesic de Casteljau algorithm.

A Bézier curve of degree d with control points b_0..b_d is, in R^n, the repeated linear
interpolation b_j^(r)(s) = (1 - s) b_j^(r-1) + s b_{j+1}^(r-1). On a manifold the linear
interpolation becomes the geodesic step ``geodesic(b_j, b_{j+1}, s)`` (Park & Ravani 1995; Popiel
& Noakes 2007). Its end velocities are d Log_{b_0} b_1 at s = 0 and -d Log_{b_d} b_{d-1} at s = 1,
which is what the C1 conditions of :mod:`morph.curves.interpolate` are built on.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..manifolds import Manifold
from ..types import ArrayLike

__all__ = ["de_casteljau", "de_casteljau_batch", "bernstein_gram"]


def de_casteljau_batch(manifold: Manifold, b: np.ndarray, s: np.ndarray) -> np.ndarray:
    """de Casteljau on m curves at once.

    Parameters
    ----------
    b : ndarray, shape (m, d + 1, *point_shape)
        Control points of each of the m curves.
    s : ndarray, shape (m,)
        One parameter value per curve.

    Returns
    -------
    ndarray, shape (m, *point_shape)
    """
    s = s[:, None]
    while b.shape[1] > 1:
        b = manifold.geodesic(b[:, :-1], b[:, 1:], s)
    return b[:, 0]


def de_casteljau(manifold: Manifold, control_points: ArrayLike, s: ArrayLike) -> np.ndarray:
    """Evaluate a Bézier curve on a manifold by the geodesic de Casteljau algorithm.

    Parameters
    ----------
    manifold : Manifold
    control_points : array_like, shape (d + 1, *point_shape)
        Control points b_0..b_d, any degree d >= 0.
    s : float or array_like, shape (m,)
        Parameter values, usually in [0, 1].

    Returns
    -------
    ndarray, shape (*point_shape) for a float s, (m, *point_shape) for an array.

    Examples
    --------
    >>> import numpy as np
    >>> from morph import Euclidean
    >>> from morph.curves import de_casteljau
    >>> de_casteljau(Euclidean(1), [[0.0], [1.0], [1.0]], 0.5)
    array([0.75])
    """
    b = manifold.check_point(control_points, "control_points")
    if b.ndim != len(manifold.point_shape) + 1:
        raise InvalidInputError(
            f"`control_points` must have shape (d + 1, {manifold.point_shape}), got {b.shape}"
        )
    s_arr = np.asarray(s, dtype=float)
    if s_arr.ndim > 1 or not np.all(np.isfinite(s_arr)):
        raise InvalidInputError("`s` must be a finite float or 1-D array of floats")
    flat = np.atleast_1d(s_arr)
    out = de_casteljau_batch(manifold, np.broadcast_to(b, (flat.size,) + b.shape), flat)
    return out[0] if s_arr.ndim == 0 else out


def bernstein_gram(n: int) -> np.ndarray:
    r"""Gram matrix of the Bernstein basis of degree n on [0, 1]:
    :math:`\int_0^1 B_j^n B_l^n\,ds = \binom{n}{j}\binom{n}{l} / ((2n + 1)\binom{2n}{j + l})`.

    Parameters
    ----------
    n : int

    Returns
    -------
    ndarray, shape (n + 1, n + 1)
    """
    from math import comb

    return np.array(
        [[comb(n, j) * comb(n, k) / ((2 * n + 1) * comb(2 * n, j + k)) for k in range(n + 1)]
         for j in range(n + 1)]
    )
