"""Principal geodesic analysis (linearised): tangent PCA of shapes at their Fréchet mean.

References
----------
P. T. Fletcher, C. Lu, S. M. Pizer, S. Joshi, *Principal geodesic analysis for the study of
nonlinear statistics of shape*, IEEE TMI 23 (2004).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..io.inputs import as_shapes, shape_space
from ..manifolds import KendallShapes
from ..types import Shapes, Weights
from .mean import FrechetMean, frechet_mean

__all__ = ["tangent_pca", "TangentPCA", "NO_VARIATION"]

#: Shapes whose Logs at the mean are all below this (radians, on unit pre-shapes) do not
#: differ beyond rounding: a PCA of them would only sort rounding noise into "modes".
NO_VARIATION = 1e-9


@dataclass(frozen=True)
class TangentPCA:
    """Principal geodesic modes of a shape set, from PCA in the tangent space at the mean.

    Attributes
    ----------
    mean : ndarray (k, dim)
        Pre-shape of the Fréchet mean.
    components : ndarray (n_components, k, dim)
        Orthonormal (in the weighted metric) horizontal tangent vectors at the mean.
    explained_variance : ndarray (n_components,)
        Variance along each mode (sum of squared scores / n).
    explained_variance_ratio : ndarray (n_components,)
        Fraction of the total tangent variance.
    scores : ndarray (n_shapes, n_components)
        Coordinates of each shape's Log along the modes.
    size, centroid : float, ndarray (dim,)
        Mean size and centroid of the inputs, to place generated shapes in the world.
    """

    mean: np.ndarray
    components: np.ndarray
    explained_variance: np.ndarray
    explained_variance_ratio: np.ndarray
    scores: np.ndarray
    space: KendallShapes
    size: float
    centroid: np.ndarray

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(self.explained_variance)

    def transform(self, x: np.ndarray) -> np.ndarray:
        """Scores of configurations x (..., k, dim) along the modes: <Log_mean z, U_j>, with z
        the pre-shape of x; shape (..., n_components). For the inputs, equal to ``scores``."""
        x = np.asarray(x, dtype=float)
        logs = self.space.log(self.mean, self.space.project(x))
        return self.space.inner(self.mean, logs[..., None, :, :], self.components)

    def mode_shape(self, i: int, a: float | np.ndarray, world: bool = True) -> np.ndarray:
        """Shape(s) at Exp_mean(a σ_i U_i) along mode i (a in standard deviations).

        Returns vertices (k, dim), or (len(a), k, dim) for an array of a; with ``world`` they are
        scaled to the inputs' mean size and moved to their mean centroid (ready to render),
        otherwise pre-shapes.
        """
        if not 0 <= i < len(self.components):
            raise InvalidInputError(f"mode {i} does not exist: there are {len(self.components)}")
        a_arr = np.asarray(a, dtype=float)
        if not np.all(np.isfinite(a_arr)):
            raise InvalidInputError(f"`a` must be finite, got {a!r}")
        v = a_arr.reshape(a_arr.shape + (1, 1)) * self.std[i] * self.components[i]
        z = self.space.exp(self.mean, v)
        return self.size * z + self.centroid if world else z


def tangent_pca(shapes: Shapes, n_components: int | None = None, *, weights: Weights = None,
                mean: FrechetMean | None = None) -> TangentPCA:
    """Principal geodesic analysis (linearised): PCA of Log_mean(z_i) in the weighted metric.

    An economy SVD of the n × (k dim) matrix of weighted Logs sqrt(w) Log_mean(z_i) (n shapes,
    k points): O(n^2 k), no (k dim)² matrix, and orthonormal modes to machine precision.

    Parameters
    ----------
    shapes : sequence of paths, meshes or (k, m) arrays
    n_components : int, optional
        Default: the rank of the Logs (at most n - 1 modes carry variance for n shapes).
    weights : "area", "uniform", array_like or None, default: None
        See :mod:`morph.io.inputs`.
    mean : FrechetMean, optional
        A mean already computed, else :func:`frechet_mean` of the shapes.

    Returns
    -------
    TangentPCA
    """
    if mean is not None and not isinstance(mean, FrechetMean):
        raise InvalidInputError(f"`mean` must be a FrechetMean (from frechet_mean), got "
                                f"{type(mean).__name__}")
    if n_components is not None and (isinstance(n_components, bool)
                                     or not isinstance(n_components, int | np.integer)):
        raise InvalidInputError(f"`n_components` must be a whole number, got {n_components!r}")
    xs, w = as_shapes(shapes, weights)
    n, k, d = xs.shape
    m = shape_space(xs, w)
    fm = mean if mean is not None else frechet_mean(xs, weights=w)
    if fm.mean.shape != (k, d):
        raise InvalidInputError(f"`mean` is a mean of ({fm.mean.shape[0]}, "
                                f"{fm.mean.shape[1]}) configurations, the shapes are ({k}, {d})")
    logs = m.log(fm.mean, m.project(xs))  # (n, k, d)
    root = np.sqrt(m.weights)[:, None]
    u, sv, vt = np.linalg.svd((logs * root).reshape(n, k * d), full_matrices=False)
    if sv[0] < NO_VARIATION:
        raise InvalidInputError(
            f"the {n} shapes do not differ (largest tangent deviation {sv[0]:.1e} rad): "
            "there is no variation to analyse")
    rank = int(np.sum(sv > 1e-10 * max(sv[0], 1e-300)))
    if mean is None:
        # At the Fréchet mean the Logs sum to zero: n shapes span at most n - 1 directions
        # (a further one would be the mean's convergence error, not variance).
        rank = min(rank, n - 1)
    if n_components is None:
        n_components = max(rank, 1)
    if not 1 <= n_components <= n:
        raise InvalidInputError(f"`n_components` must be in 1..{n}, got {n_components}")
    keep = n_components
    comps = vt[:keep].reshape(keep, k, d) / root
    scores = u[:, :keep] * sv[:keep]
    lam = sv**2
    total = lam.sum()
    var = lam[:keep] / n
    ratio = lam[:keep] / total if total > 0 else np.zeros(keep)
    centred = xs - m.centroid(xs)[:, None, :]
    sizes = m.centroid_size(centred)
    return TangentPCA(fm.mean, comps, var, ratio, scores, m, float(np.exp(np.log(sizes).mean())),
                      m.centroid(xs).mean(axis=0))
