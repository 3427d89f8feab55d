"""Euclidean space R^n (or of any array shape): the flat model every other space is compared to."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from .base import Manifold

__all__ = ["Euclidean"]


class Euclidean(Manifold):
    """Euclidean space of arrays of a fixed shape, with the Frobenius inner product.

    ``Exp_x(v) = x + v``, ``Log_x(y) = y - x``, transport is the identity.

    Parameters
    ----------
    *shape : int
        Shape of a point: ``Euclidean(3)`` is R^3, ``Euclidean(100, 3)`` holds 100 points of R^3.

    Examples
    --------
    >>> from morph import Euclidean
    >>> Euclidean(2).geodesic([0.0, 0.0], [2.0, 4.0], 0.25)
    array([0.5, 1. ])
    """

    flat = True

    def __init__(self, *shape: int):
        if not shape or any(int(n) < 1 for n in shape):
            raise InvalidInputError(f"Euclidean needs positive sizes, got {shape}")
        self.point_shape = tuple(int(n) for n in shape)
        self.tangent_shape = self.point_shape
        self.dim = int(np.prod(self.point_shape))

    def __repr__(self) -> str:
        return f"Euclidean({', '.join(map(str, self.point_shape))})"

    def exp(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.asarray(x, dtype=float) + np.asarray(v, dtype=float)

    def log(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.asarray(y, dtype=float) - np.asarray(x, dtype=float)

    def geodesic(self, x: np.ndarray, y: np.ndarray, t: float | np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return x + self._times_to_point(t) * (np.asarray(y, dtype=float) - x)

    def transport(self, x: np.ndarray, y: np.ndarray, v: np.ndarray,
                  direction: np.ndarray | None = None) -> np.ndarray:
        x, y, v = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x, y, v)))
        return v.copy()
