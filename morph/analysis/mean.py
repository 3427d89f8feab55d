"""The Fréchet (Karcher) mean of shapes in Kendall shape space.

The mean is the minimiser of the sum of squared Riemannian shape distances, found by
Riemannian gradient descent from the Procrustes average.

References
----------
H. Karcher, *Riemannian center of mass and mollifier smoothing*, Comm. Pure Appl. Math. 30
(1977).
I. L. Dryden, K. V. Mardia, *Statistical Shape Analysis*, Wiley, 2nd ed. 2016 (Procrustes
means, and how they relate to the Fréchet mean).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ConvergenceError, InvalidInputError
from ..io.inputs import as_shapes, shape_space
from ..manifolds import KendallShapes
from ..types import Shapes, Weights
from .cluster import block_sum, check_client

__all__ = ["frechet_mean", "FrechetMean", "ConvergenceWarning", "aligned_sum", "log_sum",
           "squared_distance_sum"]


class ConvergenceWarning(UserWarning):
    """An iterative shape statistic stopped before reaching its tolerance."""


@dataclass(frozen=True)
class FrechetMean:
    """Result of :func:`frechet_mean`.

    Attributes
    ----------
    mean : ndarray (k, dim)
        Pre-shape of the mean (centred, unit weighted norm).
    n_iter : int
    converged : bool
    gradient_norm : float
        Norm of the mean of the Logs at the end (the Riemannian gradient, up to a factor).
    variance : float
        Mean squared Riemannian distance to the mean.
    """

    mean: np.ndarray
    n_iter: int
    converged: bool
    gradient_norm: float
    variance: float


def frechet_mean(shapes: Shapes, *, weights: Weights = None, tol: float = 1e-10,
                 max_iter: int = 200, on_failure: str = "warn", client=None,
                 block: int = 512) -> FrechetMean:
    r"""Karcher (Fréchet) mean of shapes: the minimiser of sum_i ρ(μ, z_i)^2.

    Gradient descent with unit step, :math:`\mu \leftarrow \operatorname{Exp}_\mu(\frac1n\sum_i
    \operatorname{Log}_\mu z_i)`, from the Procrustes average; stops when the mean Log has norm
    below ``tol``. If ``max_iter`` is reached first: a :class:`ConvergenceWarning`
    (``on_failure="warn"``) or a :class:`~morph.errors.ConvergenceError` (``"raise"``).

    Parameters
    ----------
    shapes : sequence of paths, meshes or (k, m) arrays
    weights : "area", "uniform", array_like or None, default: None
        See :mod:`morph.io.inputs`.
    tol : float, default: 1e-10
        Stop when the norm of the mean Log is below this.
    max_iter : int, default: 200
    on_failure : {"warn", "raise"}, default: "warn"
    client : distributed.Client, optional
        Compute the sums over shapes (start, gradients, variance) on the workers of this Dask
        cluster, ``block`` shapes per task; each block is sent once.
    block : int, default: 512

    Returns
    -------
    FrechetMean
    """
    if on_failure not in ("warn", "raise"):
        raise InvalidInputError(f"`on_failure` must be 'warn' or 'raise', got {on_failure!r}")
    if not (isinstance(tol, int | float) and np.isfinite(tol) and tol > 0):
        raise InvalidInputError(f"`tol` must be a positive finite number, got {tol!r}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, int | np.integer) or max_iter < 0:
        raise InvalidInputError(f"`max_iter` must be a non-negative integer, got {max_iter!r}")
    xs, w = as_shapes(shapes, weights)
    m = shape_space(xs, w)
    z = m.project(xs)
    if client is None:
        def total(func, *args):
            return func(z, *args, m.weights)
    else:
        check_client(client)
        if isinstance(block, bool) or not isinstance(block, int) or block < 1:
            raise InvalidInputError(f"`block` must be a positive integer, got {block!r}")
        parts = [client.scatter(z[i : i + block], hash=False)
                 for i in range(0, len(z), block)]

        def total(func, *args):
            return block_sum(client, func, parts, *args, m.weights)
    n = len(z)
    # Start: the average of the shapes aligned to the first, projected back.
    mu = m.project(total(aligned_sum, z[0]) / n)
    n_iter = 0
    while True:
        g = total(log_sum, mu) / n
        grad_norm = float(m.norm(mu, g))
        if grad_norm < tol or n_iter == max_iter:
            break
        mu = m.exp(mu, g)
        n_iter += 1
    converged = grad_norm < tol
    if not converged:
        msg = (f"frechet_mean did not converge in {max_iter} iterations (gradient norm "
               f"{grad_norm:.2e} > tol {tol:.0e}); the shapes may be too spread out")
        if on_failure == "raise":
            raise ConvergenceError(msg)
        warnings.warn(msg, ConvergenceWarning, stacklevel=2)
    variance = float(total(squared_distance_sum, mu) / n)
    return FrechetMean(mu, n_iter, converged, grad_norm, variance)


# The sums over (blocks of) shapes, as functions of module level so that Dask workers can run
# them. Each takes the pre-shapes first and the metric's weights last.
def aligned_sum(z: np.ndarray, target: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """sum_i z_i aligned onto target."""
    return _space(z, weights).align(z, target).sum(axis=0)


def log_sum(z: np.ndarray, mu: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """sum_i Log_mu z_i."""
    return _space(z, weights).log(mu, z).sum(axis=0)


def squared_distance_sum(z: np.ndarray, mu: np.ndarray, weights: np.ndarray) -> float:
    """sum_i rho(mu, z_i)^2."""
    return float(np.sum(_space(z, weights).dist(mu, z) ** 2))


def _space(z: np.ndarray, weights: np.ndarray) -> KendallShapes:
    return KendallShapes(z.shape[-2], z.shape[-1], weights=weights)
