"""Power manifolds M^F: F points of one manifold taken as one point, all operations batched.

This is how the mesh morph's deformation space runs the generic curve code on every face at
once: a point of ``Power(SO3(), F)`` is an (F, 3, 3) array of rotations, and one call of ``exp``,
``log`` or ``geodesic`` acts on all F components (no Python loop over faces). The metric is the
product metric: the inner product is the sum of the components' and the distance the root of
the sum of their squares.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from .base import Manifold

__all__ = ["Power"]


class Power(Manifold):
    """F copies of a manifold as one: points (F, *M.point_shape), tangents (F, *M.tangent_shape).

    Parameters
    ----------
    manifold : Manifold
        The component space; its methods must broadcast over leading axes (all of morph's do).
    count : int
        The number of components F.

    Examples
    --------
    >>> import numpy as np
    >>> from morph import SO3
    >>> from morph.manifolds import Power
    >>> m = Power(SO3(), 2)
    >>> float(m.dist(np.stack([np.eye(3)] * 2), np.stack([np.eye(3)] * 2)))
    0.0
    """

    def __init__(self, manifold: Manifold, count: int):
        if not isinstance(manifold, Manifold) or int(count) < 1:
            raise InvalidInputError(f"Power needs a manifold and count >= 1, got {count}")
        self.manifold, self.count = manifold, int(count)
        self.point_shape = (self.count,) + manifold.point_shape
        self.tangent_shape = (self.count,) + manifold.tangent_shape
        self.dim = self.count * manifold.dim
        self.flat = manifold.flat
        self.has_transport_matrices = manifold.has_transport_matrices

    def __repr__(self) -> str:
        return f"Power({self.manifold!r}, {self.count})"

    def exp(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        return self.manifold.exp(x, v)

    def log(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return self.manifold.log(x, y)

    def inner(self, x: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.sum(self.manifold.inner(x, u, v), axis=-1)

    def dist(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.sqrt(np.sum(self.manifold.dist(x, y) ** 2, axis=-1))

    def geodesic(self, x: np.ndarray, y: np.ndarray, t: float | np.ndarray) -> np.ndarray:
        # The component's own (possibly more stable) geodesic, with times broadcast over F.
        t = np.asarray(t, dtype=float)
        return self.manifold.geodesic(x, y, t.reshape(t.shape + (1,)))

    def transport(self, x: np.ndarray, y: np.ndarray, v: np.ndarray,
                  direction: np.ndarray | None = None) -> np.ndarray:
        return self.manifold.transport(x, y, v, direction)

    def transport_matrices(self, x: np.ndarray, direction: np.ndarray) -> np.ndarray:
        return self.manifold.transport_matrices(x, direction)

    def to_tangent(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        return self.manifold.to_tangent(x, v)

    def check_point(self, x: np.ndarray, name: str = "x") -> np.ndarray:
        x = self._check_shape(x, self.point_shape, name)
        return self.manifold.check_point(x, name)
