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
from ..io.inputs import as_shapes, shape_space
from ..machine import check_memory
from ..manifolds import KendallShapes, kabsch_from_cross
from ..types import MeshLike, Shapes, Weights
from .cluster import check_client

__all__ = ["shape_distance", "distance_matrix", "distance_matrix_bytes", "pair_distances",
           "block_pairs",
           "DISTANCE_KINDS"]

DISTANCE_KINDS = ("riemannian", "partial", "full")


#: Temporary bytes per pair and per (dim x dim) entry while distances are computed (the cross
#: covariance, its SVD factors and their products), and the bound on them per block of rows.
PAIR_BYTES, PAIR_BLOCK_BYTES = 96, 1 << 28
#: The result and its symmetrised copy: bytes per pair of a distance matrix.
MATRIX_BYTES = 24


def distance_matrix_bytes(n: int) -> int:
    """Estimated peak memory of :func:`distance_matrix` for ``n`` shapes, in bytes.

    Parameters
    ----------
    n : int

    Returns
    -------
    int
    """
    return MATRIX_BYTES * n * n + PAIR_BLOCK_BYTES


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
        See :mod:`morph.io.inputs`.
    kind : {"riemannian", "partial", "full"}, default: "riemannian"

    Returns
    -------
    float
    """
    xs, w = as_shapes([a, b], weights, "(a, b)")
    m = shape_space(xs, w)
    return float(_convert(m.dist(m.project(xs[0]), m.project(xs[1])), kind))


def distance_matrix(shapes: Shapes, *, weights: Weights = None,
                    kind: str = "riemannian", client=None, block: int = 512) -> np.ndarray:
    """Pairwise shape distances, shape (n, n), symmetric with a zero diagonal.

    Vectorised: all the cross-covariances Z_a^T W Z_b come from one matrix product (the Gram
    matrix of the pre-shapes), and all pairs' optimal rotations from one batched SVD, so the cost
    is O(n^2 k dim^2) flops in BLAS with no Python loop over pairs. Near-zero distances, where the
    trace formula loses digits (below ~1e-4), are recomputed from the aligned configurations.

    With a ``dask.distributed`` ``client``, the pairs are computed on the cluster's workers in
    blocks of ``block`` x ``block`` shapes (each block of pre-shapes is sent once and reused by
    its row of blocks): the O(n^2) work is spread, the pre-shapes and the result stay here.

    Parameters
    ----------
    shapes : sequence of paths, meshes or (k, m) arrays
    weights : "area", "uniform", array_like or None, default: None
        See :mod:`morph.io.inputs`.
    kind : {"riemannian", "partial", "full"}, default: "riemannian"
    client : distributed.Client, optional
    block : int, default: 512
        Shapes per block with a ``client``.

    Returns
    -------
    ndarray, shape (n, n)
    """
    _convert(np.zeros(1), kind)  # check `kind` before any work
    xs, w = as_shapes(shapes, weights)
    check_memory(distance_matrix_bytes(len(xs)),
                 f"all pairwise distances of {len(xs):,} shapes", "use fewer shapes")
    m = shape_space(xs, w)
    z = m.project(xs)
    if client is None:
        rho = pair_distances(z, z, m.weights, same=True)
    else:
        rho = block_pairs(client, z, m.weights, block)
    rho = (rho + rho.T) / 2
    np.fill_diagonal(rho, 0.0)
    return _convert(rho, kind)


def pair_distances(za: np.ndarray, zb: np.ndarray, weights: np.ndarray,
                   same: bool = False) -> np.ndarray:
    """Riemannian distances ρ between every pre-shape of za (na, k, m) and of zb (nb, k, m),
    shape (na, nb); ``same``: za is zb (only pairs above the diagonal are recomputed where the
    trace formula is inaccurate).

    Parameters
    ----------
    za, zb : ndarray
    weights : ndarray, shape (k,)
    same : bool, default: False

    Returns
    -------
    ndarray, shape (na, nb)
    """
    na, k, d = za.shape
    nb = len(zb)
    fb = zb.transpose(1, 0, 2).reshape(k, nb * d)
    wb = weights[:, None] * fb
    # Rows of za in blocks: the cross-covariances and their SVDs take ~PAIR_BYTES bytes a pair,
    # far more than the result's 8.
    rows = max(1, PAIR_BLOCK_BYTES // (PAIR_BYTES * d * d * max(nb, 1)))
    sigma = np.empty((na, nb))
    for i in range(0, na, rows):
        block = za[i : i + rows]
        fa = block.transpose(1, 0, 2).reshape(k, len(block) * d)
        cross = (fa.T @ wb).reshape(len(block), d, nb, d).transpose(0, 2, 1, 3)
        _, sv = kabsch_from_cross(np.swapaxes(cross, -1, -2))  # rotation of Z_b onto Z_a
        sigma[i : i + rows] = np.clip(sv.sum(-1), -1.0, 1.0)
    rho = 2.0 * np.arctan2(np.sqrt(np.maximum(2 - 2 * sigma, 0)), np.sqrt(2 + 2 * sigma))
    # The trace formula gives rho to ~1e-16 / rho: below ~1e-4 recompute from the configurations.
    close = sigma > 1 - 1e-8
    if same:
        close = np.triu(close, 1)
    space = KendallShapes(k, d, weights=weights)
    for i, j in np.argwhere(close):  # few pairs: recompute accurately
        rho[i, j] = space.dist(za[i], zb[j])
        if same:
            rho[j, i] = rho[i, j]
    return rho


def block_pairs(client, z: np.ndarray, weights: np.ndarray, block: int) -> np.ndarray:
    """ρ for all pairs of pre-shapes z (n, k, m), computed by ``client``'s workers in blocks."""
    check_client(client)
    if isinstance(block, bool) or not isinstance(block, int) or block < 1:
        raise InvalidInputError(f"`block` must be a positive integer, got {block!r}")
    n = len(z)
    starts = list(range(0, n, block))
    parts = [client.scatter(z[i : i + block], hash=False) for i in starts]
    w = client.scatter(weights, broadcast=True, hash=False)
    tasks = {(a, b): client.submit(pair_distances, parts[a], parts[b], w, a == b, pure=False)
             for a in range(len(starts)) for b in range(a, len(starts))}
    rho = np.empty((n, n))
    for (a, b), result in zip(tasks, client.gather(list(tasks.values())), strict=True):
        ia, ib = slice(starts[a], starts[a] + block), slice(starts[b], starts[b] + block)
        rho[ia, ib] = result
        rho[ib, ia] = result.T
    return rho
