"""The unit sphere S^n in R^(n+1), with the round metric."""

from __future__ import annotations

import numpy as np

from ..errors import CutLocusError, InvalidInputError, NotOnManifoldError
from .base import Manifold, sinc

__all__ = ["Sphere"]

#: Points closer than this (in angle) to being antipodal have no unique Log.
ANTIPODAL_TOL = 1e-9
#: Tolerance on ||x|| - 1 for a point to be accepted by `check_point`.
POINT_TOL = 1e-8


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # einsum: several times faster than sum(a * b, -1) or norm() over a short last axis
    return np.einsum("...i,...i->...", a, b)


class Sphere(Manifold):
    r"""The unit sphere S^n = {x in R^(n+1) : ||x|| = 1}.

    .. math::

        \operatorname{Exp}_x v = \cos\|v\|\,x + \frac{\sin\|v\|}{\|v\|}\,v, \qquad
        \operatorname{Log}_x y = \theta\,\frac{w}{\|w\|},\quad w = y - \langle x, y\rangle x,
        \quad \theta = \operatorname{atan2}(\|w\|, \langle x, y\rangle).

    Tangent vectors at x are vectors of R^(n+1) orthogonal to x. ``log`` raises
    :class:`~morph.errors.CutLocusError` for antipodal points, where no minimising geodesic is
    unique. The distance uses ``2 atan2(||x - y||, ||x + y||)``, accurate at every angle.

    Parameters
    ----------
    n : int
        Dimension of the sphere (``Sphere(2)`` is S^2 in R^3).
    """

    def __init__(self, n: int):
        if int(n) < 1:
            raise InvalidInputError(f"Sphere needs n >= 1, got {n}")
        self.n = int(n)
        self.point_shape = (self.n + 1,)
        self.tangent_shape = (self.n + 1,)
        self.dim = self.n

    def __repr__(self) -> str:
        return f"Sphere({self.n})"

    def exp(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        v = np.asarray(v, dtype=float)
        theta = np.linalg.norm(v, axis=-1, keepdims=True)
        y = np.cos(theta) * x + sinc(theta) * v
        # Renormalise: keeps long chains of exp/log on the sphere to machine precision.
        return y / np.linalg.norm(y, axis=-1, keepdims=True)

    def log(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        c = _dot(x, y)[..., None]
        w = y - c * x
        nw = np.linalg.norm(w, axis=-1, keepdims=True)
        theta = np.arctan2(nw, c)
        if np.any(np.pi - theta < ANTIPODAL_TOL):
            raise CutLocusError("Sphere.log: the points are antipodal, Log is not defined")
        factor = np.divide(theta, nw, out=np.ones_like(nw), where=nw > 0)
        return factor * w

    def geodesic(self, x: np.ndarray, y: np.ndarray, t: float | np.ndarray) -> np.ndarray:
        r"""Great-circle point, :math:`\frac{\sin((1-t)\theta)}{\sin\theta} x +
        \frac{\sin(t\theta)}{\sin\theta} y`, written with sinc so that it is exact as theta -> 0."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        theta = self.dist(x, y)[..., None]
        if np.any(np.pi - theta < ANTIPODAL_TOL):
            raise CutLocusError("Sphere.geodesic: the points are antipodal")
        t = self._times_to_point(t)
        st = sinc(theta)
        g = (1 - t) * (sinc((1 - t) * theta) / st) * x + t * (sinc(t * theta) / st) * y
        return g / np.sqrt(_dot(g, g))[..., None]

    def dist(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        d, s = x - y, x + y
        return 2.0 * np.arctan2(np.sqrt(_dot(d, d)), np.sqrt(_dot(s, s)))

    def transport(self, x: np.ndarray, y: np.ndarray, v: np.ndarray,
                  direction: np.ndarray | None = None) -> np.ndarray:
        r"""Parallel transport along the great circle from x to y:
        :math:`v - \frac{\langle y, v\rangle}{1 + \langle x, y\rangle}(x + y)`."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        v = np.asarray(v, dtype=float)
        c = 1.0 + _dot(x, y)
        if np.any(c < ANTIPODAL_TOL**2):
            raise CutLocusError("Sphere.transport: the points are antipodal")
        return v - (_dot(y, v) / c)[..., None] * (x + y)

    def to_tangent(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Orthogonal projection of an ambient vector v onto the tangent space at x."""
        x = np.asarray(x, dtype=float)
        v = np.asarray(v, dtype=float)
        return v - _dot(x, v)[..., None] * x

    def check_point(self, x: np.ndarray, name: str = "x") -> np.ndarray:
        """x as float64 unit vectors; raise :class:`NotOnManifoldError` if ||x|| is not 1
        (within 1e-8, or ~1e-5 for float32 input, which is then renormalised)."""
        tol = self._point_tol(x, POINT_TOL)
        x = self._check_shape(x, self.point_shape, name)
        norm = np.linalg.norm(x, axis=-1, keepdims=True)
        err = np.abs(norm - 1.0)
        if np.any(err > tol):
            raise NotOnManifoldError(
                f"`{name}` is not on {self!r}: its norm differs from 1 by {err.max():.3g}"
            )
        return x / norm if tol > POINT_TOL else x
