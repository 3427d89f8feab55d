"""The small interface every manifold implements, and the defaults derived from it.

A manifold is a light object that stores only its size. All methods broadcast over leading axes:
a point array of shape ``(*batch, *point_shape)`` is a batch of points, a tangent array of shape
``(*batch, *tangent_shape)`` a batch of tangent vectors. A subclass implements ``exp``, ``log``,
``inner``, ``transport`` and ``check_point`` (and ``to_tangent`` where tangent vectors are
constrained); ``norm``, ``dist`` and ``geodesic`` are derived here (as in ManifoldsBase.jl) and
may be overridden by faster or more stable closed forms.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError

__all__ = ["Manifold", "sinc"]


def sinc(x: np.ndarray) -> np.ndarray:
    """sin(x)/x, with its Taylor series below 1e-4 (where the quotient loses digits)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-4
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 6.0, np.sin(safe) / safe)


class Manifold:
    """Base of the manifolds: derived methods and the shared helpers.

    Attributes
    ----------
    point_shape : tuple of int
        Shape of one point.
    tangent_shape : tuple of int
        Shape of one tangent vector (its representation, see each manifold).
    dim : int
        Dimension of the manifold.
    flat : bool
        Zero curvature, with every tangent space in one representation and transport the
        identity in it (R^n, SPD(n) under either of its metrics): a polygon's development is
        then the running sum of its chords (Manifolds.jl's ``is_flat``).
    """

    point_shape: tuple[int, ...] = ()
    tangent_shape: tuple[int, ...] = ()
    dim: int = 0
    flat: bool = False
    #: Whether :meth:`transport_matrices` gives transports as small matrices (SO(3)).
    has_transport_matrices: bool = False

    # -- to implement ------------------------------------------------------------------------
    def exp(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        """Exponential map Exp_x(v)."""
        raise NotImplementedError(f"{type(self).__name__} does not implement `exp`")

    def log(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        """Logarithmic map Log_x(y), the inverse of Exp_x."""
        raise NotImplementedError(f"{type(self).__name__} does not implement `log`")

    def inner(self, x: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Riemannian inner product <u, v>_x; default: the Euclidean one of the representation."""
        axes = tuple(range(-len(self.tangent_shape), 0))
        return np.sum(np.asarray(u) * np.asarray(v), axis=axes)

    def transport(
        self, x: np.ndarray, y: np.ndarray, v: np.ndarray, direction: np.ndarray | None = None
    ) -> np.ndarray:  # pragma: no cover - interface
        """Move a tangent vector v at x to the tangent space at y, along the geodesic x -> y.

        ``direction``, when the caller has it, is Log_x y: spaces whose transport needs it
        (SO(3)) then skip computing it, the others ignore it (Manifolds.jl's
        ``parallel_transport_direction``)."""
        raise NotImplementedError(f"{type(self).__name__} does not implement `transport`")

    def transport_matrices(self, x: np.ndarray, direction: np.ndarray
                           ) -> np.ndarray:  # pragma: no cover - interface
        """The transport from x along the geodesic in ``direction`` to its end, as matrices
        (..., d, d) acting on the last axis of the tangent representation; only where
        ``has_transport_matrices`` (a space whose matrices would be large has none)."""
        raise NotImplementedError(f"{type(self).__name__} has no transport matrices")

    def to_tangent(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Projection of an array onto the tangent space at x; default: v itself (spaces whose
        tangent representation has no constraint, such as R^n or SO(3)'s angular velocities)."""
        return np.asarray(v, dtype=float)

    def check_point(self, x: np.ndarray, name: str = "x") -> np.ndarray:
        """Return x as a float array if it is a (batch of) point(s); raise otherwise."""
        return self._check_shape(x, self.point_shape, name)

    def check_tangent_shape(self, v: np.ndarray, name: str = "v") -> np.ndarray:
        """Return v as a float array if it has the shape of (a batch of) tangent vectors."""
        return self._check_shape(v, self.tangent_shape, name)

    # -- derived -----------------------------------------------------------------------------
    def norm(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Norm ||v||_x = sqrt(<v, v>_x)."""
        return np.sqrt(np.maximum(self.inner(x, v, v), 0.0))

    def dist(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Geodesic distance d(x, y) = ||Log_x y||_x."""
        return self.norm(x, self.log(x, y))

    def geodesic(self, x: np.ndarray, y: np.ndarray, t: float | np.ndarray) -> np.ndarray:
        """Point at time t of the minimising geodesic from x (t = 0) to y (t = 1).

        Parameters
        ----------
        x, y : ndarray, shape (*batch, *point_shape)
        t : float or ndarray, shape T
            The times. The result has batch shape ``broadcast(batch, T)``: a single pair of
            points and a 1-D array of m times give m points; batches of m pairs and m times give
            one point per pair.

        Returns
        -------
        ndarray, shape (*broadcast(batch, T), *point_shape)
        """
        v = self.log(x, y)
        return self.exp(x, self._times_to_tangent(t) * v)

    def zero_vector(self, x: np.ndarray) -> np.ndarray:
        """The zero tangent vector at x."""
        x = np.asarray(x, dtype=float)
        batch = x.shape[: x.ndim - len(self.point_shape)]
        return np.zeros(batch + self.tangent_shape)

    # -- helpers -----------------------------------------------------------------------------
    def _times_to_tangent(self, t: float | np.ndarray) -> np.ndarray:
        """Reshape times so that they broadcast against tangent arrays."""
        t = np.asarray(t, dtype=float)
        return t.reshape(t.shape + (1,) * len(self.tangent_shape))

    def _times_to_point(self, t: float | np.ndarray) -> np.ndarray:
        """Reshape times so that they broadcast against point arrays."""
        t = np.asarray(t, dtype=float)
        return t.reshape(t.shape + (1,) * len(self.point_shape))

    @staticmethod
    def _point_tol(x, tol: float) -> float:
        """Tolerance for a point given as ``x``: ``tol`` for float64, looser for lower precision
        (a float32 unit vector is only unit to ~1e-7)."""
        dtype = getattr(x, "dtype", np.dtype(float))
        if np.issubdtype(dtype, np.floating) and np.finfo(dtype).eps > np.finfo(float).eps:
            return max(tol, 100 * float(np.finfo(dtype).eps))
        return tol

    def _check_shape(self, x, shape: tuple[int, ...], name: str) -> np.ndarray:
        try:
            x = np.asarray(x, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"`{name}` is not a numeric array: {exc}") from None
        if x.ndim < len(shape) or x.shape[x.ndim - len(shape) :] != shape:
            raise InvalidInputError(
                f"`{name}` must have trailing shape {shape} for {self!r}, got shape {x.shape}"
            )
        if not np.all(np.isfinite(x)):
            raise InvalidInputError(f"`{name}` contains NaN or Inf")
        return x
