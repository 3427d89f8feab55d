"""Distances between shapes: Riemannian (ρ), partial and full Procrustes.

References
----------
D. G. Kendall, D. Barden, T. K. Carne, H. Le, *Shape and Shape Theory*, Wiley, 1999.
I. L. Dryden, K. V. Mardia, *Statistical Shape Analysis*, Wiley, 2nd ed. 2016 (distances
ρ, d_P = 2 sin(ρ/2), d_F = sin ρ; Procrustes means).
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..manifolds import kabsch_from_cross
from ..types import MeshLike, Shapes, Weights
from .inputs import as_shapes, shape_space

__all__ = ["shape_distance", "distance_matrix", "DISTANCE_KINDS"]

DISTANCE_KINDS = ("riemannian", "partial", "full")


def _convert(rho: np.ndarray, kind: str) -> np.ndarray:
    if kind == "riemannian":
        return rho
    if kind == "partial":
        return 2.0 * np.sin(rho / 2.0)
    if kind == "full":
        return np.sin(rho)
    raise InvalidInputError(f"`kind` must be one of {', '.join(DISTANCE_KINDS)}, got {kind!r}")


def shape_distance(a: MeshLike, b: MeshLike, *, weights: Weights = None,
                   kind: str = "riemannian") -> float:
    r"""Distance between the shapes of two configurations (translation, scale and rotation
    removed; proper rotations only, so mirror images are not identified).

    ``"riemannian"``: ρ = 2 atan2(‖Z_a − Z_b^*‖, ‖Z_a + Z_b^*‖) ∈ [0, π/2];
    ``"partial"`` (partial Procrustes): 2 sin(ρ/2) = ‖Z_a − Z_b^*‖;
    ``"full"`` (full Procrustes): sin ρ.

    Parameters
    ----------
    a, b : path, mesh or array_like, shape (k, m)
    weights : "area", "uniform", array_like or None, default: None
        See :mod:`morph.analysis.inputs`.
    kind : {"riemannian", "partial", "full"}, default: "riemannian"

    Returns
    -------
    float
    """
    xs, w = as_shapes([a, b], weights, "(a, b)")
    m = shape_space(xs, w)
    return float(_convert(m.dist(m.project(xs[0]), m.project(xs[1])), kind))


def distance_matrix(shapes: Shapes, *, weights: Weights = None,
                    kind: str = "riemannian") -> np.ndarray:
    """Pairwise shape distances, shape (n, n), symmetric with a zero diagonal.

    Vectorised: all the cross-covariances Z_a^T W Z_b come from one matrix product (the Gram
    matrix of the pre-shapes), and all pairs' optimal rotations from one batched SVD, so the cost
    is O(n^2 k dim^2) flops in BLAS with no Python loop over pairs. Near-zero distances, where the
    trace formula loses digits (below ~1e-4), are recomputed from the aligned configurations.

    Parameters
    ----------
    shapes : sequence of paths, meshes or (k, m) arrays
    weights : "area", "uniform", array_like or None, default: None
        See :mod:`morph.analysis.inputs`.
    kind : {"riemannian", "partial", "full"}, default: "riemannian"

    Returns
    -------
    ndarray, shape (n, n)
    """
    xs, w = as_shapes(shapes, weights)
    n, k, d = xs.shape
    m = shape_space(xs, w)
    z = m.project(xs)
    flat = z.transpose(1, 0, 2).reshape(k, n * d)
    gram = flat.T @ (m.weights[:, None] * flat)
    cross = gram.reshape(n, d, n, d).transpose(0, 2, 1, 3)  # cross[a, b] = Z_a^T W Z_b
    _, s = kabsch_from_cross(np.swapaxes(cross, -1, -2))  # rotation of Z_b onto Z_a
    sigma = np.clip(s.sum(-1), -1.0, 1.0)
    rho = 2.0 * np.arctan2(np.sqrt(np.maximum(2 - 2 * sigma, 0)), np.sqrt(2 + 2 * sigma))
    # The trace formula gives rho to ~1e-16 / rho: below ~1e-4 recompute from the configurations.
    close = np.argwhere(np.triu(sigma > 1 - 1e-8, 1))
    for i, j in close:  # few pairs: recompute accurately
        rho[i, j] = rho[j, i] = m.dist(z[i], z[j])
    rho = (rho + rho.T) / 2
    np.fill_diagonal(rho, 0.0)
    return _convert(rho, kind)
