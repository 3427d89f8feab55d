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
from ..types import Shapes, Weights
from .inputs import as_shapes, shape_space

__all__ = ["frechet_mean", "FrechetMean", "ConvergenceWarning"]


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
                 max_iter: int = 200, on_failure: str = "warn") -> FrechetMean:
    r"""Karcher (Fréchet) mean of shapes: the minimiser of sum_i ρ(μ, z_i)^2.

    Gradient descent with unit step, :math:`\mu \leftarrow \operatorname{Exp}_\mu(\frac1n\sum_i
    \operatorname{Log}_\mu z_i)`, from the Procrustes average; stops when the mean Log has norm
    below ``tol``. If ``max_iter`` is reached first: a :class:`ConvergenceWarning`
    (``on_failure="warn"``) or a :class:`~morph.errors.ConvergenceError` (``"raise"``).

    Parameters
    ----------
    shapes : sequence of paths, meshes or (k, m) arrays
    weights : "area", "uniform", array_like or None, default: None
        See :mod:`morph.analysis.inputs`.
    tol : float, default: 1e-10
        Stop when the norm of the mean Log is below this.
    max_iter : int, default: 200
    on_failure : {"warn", "raise"}, default: "warn"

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
    # Start: the average of the shapes aligned to the first, projected back.
    mu = m.project(np.mean(m.align(z, z[0]), axis=0))
    n_iter = 0
    while True:
        g = np.mean(m.log(mu, z), axis=0)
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
    variance = float(np.mean(m.dist(mu, z) ** 2))
    return FrechetMean(mu, n_iter, converged, grad_norm, variance)
