"""Curves on any manifold: geodesic de Casteljau, C1 composite Bézier curves, their energy."""

from .bezier import bernstein_gram, de_casteljau, de_casteljau_batch
from .composite import PiecewiseBezier, check_times, segment_index
from .energy import acceleration_energy
from .evaluators import BernsteinCurve, QuaternionCurve, bernstein
from .interpolate import METHODS, interpolate

__all__ = ["de_casteljau", "de_casteljau_batch", "bernstein_gram", "PiecewiseBezier",
           "check_times", "segment_index", "interpolate", "METHODS", "acceleration_energy",
           "BernsteinCurve", "QuaternionCurve", "bernstein"]
