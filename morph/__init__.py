"""morph: C1 piecewise-Bézier morphs of meshes in Kendall shape space.

The layers, each depending only on those above it in this list:
:mod:`morph.manifolds` (exp/log/inner/dist/transport per space) → :mod:`morph.bezier` and
:mod:`morph.spline` (geodesic de Casteljau, C1 composite curves) → shapes → render → cli.
"""

from .bezier import de_casteljau
from .errors import (
    ConvergenceError,
    CutLocusError,
    InvalidInputError,
    KeyframeError,
    MorphError,
    NotOnManifoldError,
    SingularShapeError,
)
from .manifolds import SO3, Euclidean, KendallShapes, Manifold, Sphere
from .shapes import (
    ConvergenceWarning,
    FrechetMean,
    KeyframeSpan,
    MeshMorph,
    Similarity,
    TangentPCA,
    align,
    distance_matrix,
    frechet_mean,
    load_keyframes,
    reference_frames,
    shape_distance,
    tangent_pca,
    vertex_weights,
    write_sequence,
)
from .spline import PiecewiseBezier, acceleration_energy, interpolate

__version__ = "0.1.0"

__all__ = [
    "Manifold",
    "Euclidean",
    "Sphere",
    "SO3",
    "KendallShapes",
    "de_casteljau",
    "interpolate",
    "PiecewiseBezier",
    "acceleration_energy",
    "MeshMorph",
    "KeyframeSpan",
    "load_keyframes",
    "reference_frames",
    "vertex_weights",
    "write_sequence",
    "shape_distance",
    "distance_matrix",
    "align",
    "Similarity",
    "frechet_mean",
    "FrechetMean",
    "tangent_pca",
    "TangentPCA",
    "ConvergenceWarning",
    "MorphError",
    "InvalidInputError",
    "NotOnManifoldError",
    "CutLocusError",
    "SingularShapeError",
    "KeyframeError",
    "ConvergenceError",
]
