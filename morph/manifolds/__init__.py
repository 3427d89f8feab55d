"""Manifolds: small objects with exp, log, inner, dist, geodesic and transport.

One module per space; every method broadcasts over leading (batch) axes. :class:`KeyframeSpan`
is Kendall's shape space restricted to the span of a few keyframes (the mesh morph's fast path).
"""

from .base import Manifold
from .euclidean import Euclidean
from .kendall import KendallShapes, kabsch_from_cross, rotation_from_cross, weighted_kabsch
from .power import Power
from .so3 import SO3
from .span import KeyframeSpan
from .spd import SPD
from .sphere import Sphere

__all__ = ["Manifold", "Euclidean", "Sphere", "SO3", "KendallShapes", "KeyframeSpan", "SPD",
           "Power",
           "weighted_kabsch", "kabsch_from_cross", "rotation_from_cross"]
