"""Shape analysis in Kendall shape space: distances, alignment, Fréchet mean, tangent PCA.

Shapes are configurations of k points in R^dim (mesh vertices, landmarks), given as arrays, or
meshes (trimesh / pyvista) whose vertices are used. Weights define the metric
tr(X^T diag(w) Y) (``None``: uniform; for meshes, e.g. :func:`morph.vertex_weights`).

References
----------
D. G. Kendall, D. Barden, T. K. Carne, H. Le, *Shape and Shape Theory*, Wiley, 1999.
I. L. Dryden, K. V. Mardia, *Statistical Shape Analysis*, Wiley, 2nd ed. 2016 (distances
ρ, d_P = 2 sin(ρ/2), d_F = sin ρ; Procrustes means).
P. T. Fletcher, C. Lu, S. M. Pizer, S. Joshi, *Principal geodesic analysis for the study of
nonlinear statistics of shape*, IEEE TMI 23 (2004).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ConvergenceError, InvalidInputError
from ..manifolds import KendallShapes
from ..manifolds.kendall import _kabsch_from_cross
from .keyframes import as_float_array

__all__ = ["shape_distance", "distance_matrix", "align", "Similarity", "frechet_mean",
           "FrechetMean", "tangent_pca", "TangentPCA", "ConvergenceWarning", "DISTANCE_KINDS"]

DISTANCE_KINDS = ("riemannian", "partial", "full")


class ConvergenceWarning(UserWarning):
    """An iterative shape statistic stopped before reaching its tolerance."""


def _vertices(shape, name: str) -> np.ndarray:
    if hasattr(shape, "vertices"):
        shape = shape.vertices
    elif hasattr(shape, "points") and hasattr(shape, "n_cells"):
        shape = shape.points
    x = as_float_array(shape, f"`{name}`")
    if x.ndim != 2 or x.shape[1] < 2 or x.shape[0] < 3:
        raise InvalidInputError(f"`{name}` must have shape (k >= 3, dim >= 2), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InvalidInputError(f"`{name}` contains NaN or Inf")
    return x


def _stack(shapes, name: str = "shapes") -> np.ndarray:
    items = list(shapes) if not isinstance(shapes, np.ndarray) or shapes.ndim == 3 else None
    if items is None:
        raise InvalidInputError(f"`{name}` must be a sequence of (k, dim) configurations")
    xs = [_vertices(s, f"{name}[{i}]") for i, s in enumerate(items)]
    if len(xs) == 0:
        raise InvalidInputError(f"`{name}` is empty")
    for i, x in enumerate(xs[1:], start=1):
        if x.shape != xs[0].shape:
            raise InvalidInputError(
                f"`{name}[{i}]` has shape {x.shape}, expected {xs[0].shape} like `{name}[0]`")
    return np.stack(xs)


def _space(k: int, dim: int, weights) -> KendallShapes:
    return KendallShapes(k, dim=dim, weights=weights)


def _convert(rho: np.ndarray, kind: str) -> np.ndarray:
    if kind == "riemannian":
        return rho
    if kind == "partial":
        return 2.0 * np.sin(rho / 2.0)
    if kind == "full":
        return np.sin(rho)
    raise InvalidInputError(f"`kind` must be one of {', '.join(DISTANCE_KINDS)}, got {kind!r}")


def shape_distance(a, b, weights=None, kind: str = "riemannian") -> float:
    r"""Distance between the shapes of two configurations (translation, scale and rotation
    removed; proper rotations only, so mirror images are not identified).

    ``"riemannian"``: ρ = 2 atan2(‖Z_a − Z_b^*‖, ‖Z_a + Z_b^*‖) ∈ [0, π/2];
    ``"partial"`` (partial Procrustes): 2 sin(ρ/2) = ‖Z_a − Z_b^*‖;
    ``"full"`` (full Procrustes): sin ρ.
    """
    x, y = _vertices(a, "a"), _vertices(b, "b")
    if x.shape != y.shape:
        raise InvalidInputError(f"`a` and `b` must have the same shape, got {x.shape}, {y.shape}")
    m = _space(x.shape[0], x.shape[1], weights)
    return float(_convert(m.dist(m.project(x), m.project(y)), kind))


def distance_matrix(shapes, weights=None, kind: str = "riemannian") -> np.ndarray:
    """Pairwise shape distances, shape (n, n), symmetric with a zero diagonal.

    Vectorised: all the cross-covariances Z_a^T W Z_b come from one matrix product (the Gram
    matrix of the pre-shapes), and all pairs' optimal rotations from one batched SVD, so the cost
    is O(n^2 k dim^2) flops in BLAS with no Python loop over pairs. Near-zero distances, where the
    trace formula loses digits (below ~1e-4), are recomputed from the aligned configurations.
    """
    xs = _stack(shapes)
    n, k, d = xs.shape
    m = _space(k, d, weights)
    z = m.project(xs)
    flat = z.transpose(1, 0, 2).reshape(k, n * d)
    gram = flat.T @ (m.weights[:, None] * flat)
    cross = gram.reshape(n, d, n, d).transpose(0, 2, 1, 3)  # cross[a, b] = Z_a^T W Z_b
    _, s = _kabsch_from_cross(np.swapaxes(cross, -1, -2))  # rotation of Z_b onto Z_a
    sigma = np.clip(s.sum(-1), -1.0, 1.0)
    rho = 2.0 * np.arctan2(np.sqrt(np.maximum(2 - 2 * sigma, 0)), np.sqrt(2 + 2 * sigma))
    # The trace formula gives rho to ~1e-16 / rho: below ~1e-4 recompute from the configurations.
    close = np.argwhere(np.triu(sigma > 1 - 1e-8, 1))
    for i, j in close:  # few pairs: recompute accurately
        rho[i, j] = rho[j, i] = m.dist(z[i], z[j])
    rho = (rho + rho.T) / 2
    np.fill_diagonal(rho, 0.0)
    return _convert(rho, kind)


@dataclass(frozen=True)
class Similarity:
    """x -> scale * x @ rotation + translation (rotation proper, row-vector convention)."""

    rotation: np.ndarray
    scale: float
    translation: np.ndarray

    def apply(self, x) -> np.ndarray:
        return self.scale * np.asarray(x, dtype=float) @ self.rotation + self.translation

    def as_matrix(self) -> np.ndarray:
        """4x4 homogeneous matrix acting on column vectors."""
        d = len(self.translation)
        h = np.eye(d + 1)
        h[:d, :d] = self.scale * self.rotation.T
        h[:d, d] = self.translation
        return h


def align(a, b, weights=None, scale: bool = True) -> tuple[np.ndarray, Similarity]:
    """Move configuration a onto b by the optimal similarity (weighted least squares).

    Rotation: weighted Kabsch, proper only; scale (if ``scale``):
    tr(R^T A0^T W B0) / ||A0||_W^2; translation: matches the weighted centroids.

    Returns
    -------
    aligned : ndarray, shape (k, dim)
        a moved onto b.
    transform : Similarity
        with ``transform.apply(a) == aligned``.
    """
    x, y = _vertices(a, "a"), _vertices(b, "b")
    if x.shape != y.shape:
        raise InvalidInputError(f"`a` and `b` must have the same shape, got {x.shape}, {y.shape}")
    m = _space(x.shape[0], x.shape[1], weights)
    ca, cb = m.centroid(x), m.centroid(y)
    x0, y0 = x - ca, y - cb
    r, s = m.kabsch(y0, x0)
    norm2 = m.inner(x0, x0, x0)
    if norm2 <= 0:
        raise InvalidInputError("`a` is degenerate: all its points coincide")
    c = float(s.sum() / norm2) if scale else 1.0
    t = Similarity(r, c, cb - c * ca @ r)
    return t.apply(x), t


@dataclass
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


def frechet_mean(shapes, weights=None, *, tol: float = 1e-10, max_iter: int = 200,
                 on_failure: str = "warn") -> FrechetMean:
    r"""Karcher (Fréchet) mean of shapes: the minimiser of sum_i ρ(μ, z_i)^2.

    Gradient descent with unit step, :math:`\mu \leftarrow \operatorname{Exp}_\mu(\frac1n\sum_i
    \operatorname{Log}_\mu z_i)`, from the Procrustes average; stops when the mean Log has norm
    below ``tol``. If ``max_iter`` is reached first: a :class:`ConvergenceWarning`
    (``on_failure="warn"``) or a :class:`~morph.errors.ConvergenceError` (``"raise"``).
    """
    if on_failure not in ("warn", "raise"):
        raise InvalidInputError(f"`on_failure` must be 'warn' or 'raise', got {on_failure!r}")
    if not (isinstance(tol, int | float) and np.isfinite(tol) and tol > 0):
        raise InvalidInputError(f"`tol` must be a positive finite number, got {tol!r}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, int | np.integer) or max_iter < 0:
        raise InvalidInputError(f"`max_iter` must be a non-negative integer, got {max_iter!r}")
    xs = _stack(shapes)
    n, k, d = xs.shape
    m = _space(k, d, weights)
    z = m.project(xs)
    # Start: the average of the shapes aligned to the first, projected back.
    mu = m.project(np.mean(m.align(z[0], z), axis=0))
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


@dataclass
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

    def mode_shape(self, i: int, a: float | np.ndarray, world: bool = True) -> np.ndarray:
        """Shape(s) at Exp_mean(a σ_i U_i) along mode i (a in standard deviations).

        Returns vertices (k, dim), or (len(a), k, dim) for an array of a; with ``world`` they are
        scaled to the inputs' mean size and moved to their mean centroid (ready to render),
        otherwise pre-shapes.
        """
        if not 0 <= i < len(self.components):
            raise InvalidInputError(f"mode {i} does not exist: there are {len(self.components)}")
        a_arr = np.asarray(a, dtype=float)
        v = a_arr.reshape(a_arr.shape + (1, 1)) * self.std[i] * self.components[i]
        z = self.space.exp(self.mean, v)
        return self.size * z + self.centroid if world else z


def tangent_pca(shapes, n_components: int | None = None, weights=None, *,
                mean: FrechetMean | None = None) -> TangentPCA:
    """Principal geodesic analysis (linearised): PCA of Log_mean(z_i) in the weighted metric.

    An economy SVD of the n × (k dim) matrix of weighted Logs sqrt(w) Log_mean(z_i) (n shapes,
    k points): O(n^2 k), no (k dim)² matrix, and orthonormal modes to machine precision.
    """
    xs = _stack(shapes)
    n, k, d = xs.shape
    m = _space(k, d, weights)
    fm = mean or frechet_mean(xs, weights)
    logs = m.log(fm.mean, m.project(xs))  # (n, k, d)
    root = np.sqrt(m.weights)[:, None]
    u, sv, vt = np.linalg.svd((logs * root).reshape(n, k * d), full_matrices=False)
    rank = int(np.sum(sv > 1e-10 * max(sv[0], 1e-300)))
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
