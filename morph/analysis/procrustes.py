r"""Generalised Procrustes analysis (GPA), as in geometric morphometrics.

Each configuration is centred and scaled to unit centroid size (its pre-shape Z_i), then all are
turned onto a common consensus M, which is re-estimated as their mean, until it no longer moves
(Gower 1975; Rohlf & Slice 1990):

    R_i = argmin_R ||Z_i R - M||,    M <- normalise(mean_i β_i Z_i R_i).

- ``scaling="partial"`` (β_i = 1): the aligned configurations keep unit size; this is geomorph's
  ``gpagen`` and Morpho's ``procSym``. The consensus maximises Σ cos ρ_i (ρ_i the Riemannian
  shape distance to it): it minimises the partial Procrustes distances Σ (2 sin(ρ_i / 2))^2.
- ``scaling="full"`` (β_i = cos ρ_i, each aligned configuration also scaled onto M): the full
  Procrustes mean (``procGPA`` in R's shapes), the maximiser of Σ cos^2 ρ_i. In 2-D it is the
  dominant eigenvector of the complex sum of squares Σ z_i z_i^* (Kent 1994).

**How it relates to** :func:`~morph.frechet_mean`: the Fréchet mean minimises Σ ρ_i^2. The three
criteria agree to second order in the spread (cos ρ = 1 - ρ^2 / 2 + O(ρ^4)), so the means differ
by O(ρ^3) for concentrated data and coincide for two shapes (the geodesic midpoint) and for
symmetric data; the tests check both.

Procrustes tangent coordinates: the orthogonal projection of the aligned configurations onto the
tangent space at the consensus, T_i = A_i - <A_i, M> M (what morphometric PCA works on).

References: J. C. Gower, *Generalized Procrustes analysis*, Psychometrika 40 (1975);
F. J. Rohlf, D. Slice, *Extensions of the Procrustes method*, Syst. Zool. 39 (1990);
J. T. Kent, *The complex Bingham distribution and shape analysis*, JRSS B 56 (1994);
I. L. Dryden, K. V. Mardia, *Statistical Shape Analysis*, 2nd ed., Wiley 2016, chapter 7.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..io.inputs import as_shapes, shape_space
from ..types import Shapes, Weights
from .mean import ConvergenceWarning

__all__ = ["procrustes", "Procrustes", "SCALINGS"]

SCALINGS = ("partial", "full")


@dataclass(frozen=True)
class Procrustes:
    """Result of :func:`procrustes`.

    Attributes
    ----------
    aligned : ndarray, shape (n, k, d)
        The configurations centred, scaled (unit size; ``"full"``: times cos ρ_i) and turned
        onto the consensus.
    consensus : ndarray, shape (k, d)
        Unit centroid size.
    centroid_sizes : ndarray, shape (n,)
        Of the configurations as given (SCALE applied for landmark files).
    tangent : ndarray, shape (n, k, d)
        Procrustes tangent coordinates at the consensus.
    rotations : ndarray, shape (n, d, d)
        ``aligned_i = beta_i * Z_i @ rotations_i`` with Z_i the pre-shape.
    distances : ndarray, shape (n,)
        Riemannian shape distance ρ_i of each configuration to the consensus.
    scaling : str
    n_iter : int
    converged : bool
    """

    aligned: np.ndarray
    consensus: np.ndarray
    centroid_sizes: np.ndarray
    tangent: np.ndarray
    rotations: np.ndarray
    distances: np.ndarray
    scaling: str
    n_iter: int
    converged: bool


def procrustes(shapes: Shapes, *, scaling: str = "partial", weights: Weights = None,
               tol: float = 1e-12, max_iter: int = 200) -> Procrustes:
    """Generalised Procrustes analysis of configurations (see the module docstring).

    Parameters
    ----------
    shapes : sequence of paths, meshes, landmark files or (k, d) arrays
    scaling : {"partial", "full"}, default: "partial"
    weights : "area", "uniform", array_like or None, default: None
        See :mod:`morph.io.inputs` (landmarks: uniform).
    tol : float, default: 1e-12
        Stop when the consensus moves by less than this (unit size).
    max_iter : int, default: 200

    Returns
    -------
    Procrustes
    """
    if scaling not in SCALINGS:
        raise InvalidInputError(f"`scaling` must be 'partial' or 'full', got {scaling!r}")
    if not (isinstance(tol, int | float) and np.isfinite(tol) and tol > 0):
        raise InvalidInputError(f"`tol` must be a positive finite number, got {tol!r}")
    xs, w = as_shapes(shapes, weights)
    space = shape_space(xs, w)
    sizes = space.centroid_size(xs)
    z = space.project(xs)
    consensus = z[0]
    converged, n_iter = False, 0
    while n_iter < max_iter:
        aligned, rot, beta = _fit(space, z, consensus, scaling)
        new = space.project(aligned.mean(axis=0))
        # Keep the consensus in the first one's orientation (it is only defined up to rotation).
        new = new @ space.kabsch(new, consensus)[0]
        step = float(space.norm(consensus, new - consensus))
        consensus = new
        n_iter += 1
        if step < tol:
            converged = True
            break
    if not converged:
        warnings.warn(f"procrustes did not converge in {max_iter} iterations", ConvergenceWarning,
                      stacklevel=2)
    aligned, rot, beta = _fit(space, z, consensus, scaling)
    tangent = aligned - space.inner(consensus, aligned, consensus)[:, None, None] * consensus
    return Procrustes(aligned, consensus, sizes, tangent, rot,
                      space.dist(consensus, z), scaling, n_iter, converged)


def _fit(space, z: np.ndarray, target: np.ndarray, scaling: str):
    """Each pre-shape turned (and, full: scaled) onto the target."""
    rot, _ = space.kabsch(z, target)
    turned = z @ rot
    beta = np.ones(len(z))
    if scaling == "full":
        beta = np.clip(space.inner(target, turned, target), 0.0, 1.0)
    return turned * beta[:, None, None], rot, beta
