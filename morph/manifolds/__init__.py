"""Manifolds: small objects with exp, log, inner, dist, geodesic and transport.

One module per space; every method broadcasts over leading (batch) axes.
"""

from ._base import Manifold
from .euclidean import Euclidean
from .kendall import KendallShapes, weighted_kabsch
from .so3 import SO3
from .sphere import Sphere

__all__ = ["Manifold", "Euclidean", "Sphere", "SO3", "KendallShapes", "weighted_kabsch"]
