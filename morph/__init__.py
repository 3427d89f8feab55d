"""morph: C1 piecewise-Bézier morphs of meshes in Kendall shape space.

The layers, each importing only from those before it in this list:
:mod:`morph.errors` and :mod:`morph.output` (shared by all) → :mod:`morph.manifolds`
(exp/log/inner/dist/transport per space) → :mod:`morph.curves` (geodesic de Casteljau, C1
composite curves) → :mod:`morph.mesh` (keyframe I/O, weights, the morphs) →
:mod:`morph.analysis` (distances, means, modes) → :mod:`morph.render` (scene, writers) →
:mod:`morph.cli`. :mod:`morph.paper` holds the 2014 paper's examples and figures.
"""

from .analysis import (
    ConvergenceWarning,
    FrechetMean,
    Procrustes,
    Similarity,
    TangentPCA,
    align,
    distance_matrix,
    frechet_mean,
    procrustes,
    shape_distance,
    tangent_pca,
)
from .curves import PiecewiseBezier, acceleration_energy, de_casteljau, interpolate
from .errors import (
    ConvergenceError,
    CutLocusError,
    EncoderError,
    InvalidInputError,
    KeyframeError,
    MorphError,
    NotOnManifoldError,
    SingularShapeError,
    UnsafeOutputError,
)
from .manifolds import SO3, Euclidean, KendallShapes, KeyframeSpan, Manifold, Sphere
from .mesh import (
    AnimationExport,
    KeyframeMorph,
    LandmarkMorph,
    Landmarks,
    MeshMorph,
    MorphTargets,
    VertexBlend,
    example_keyframes,
    example_landmarks,
    export_animation,
    load_keyframes,
    load_landmarks,
    load_shape_keys,
    morph_between,
    morph_targets,
    vertex_weights,
    write_landmarks_csv,
    write_mesh,
    write_sequence,
    write_tps,
)
from .render import Camera, RenderInfo, RenderStyle, render_frames, render_morph, render_still

__version__ = "0.1.0"

__all__ = [
    "Manifold",
    "Euclidean",
    "Sphere",
    "SO3",
    "KendallShapes",
    "KeyframeSpan",
    "de_casteljau",
    "interpolate",
    "PiecewiseBezier",
    "acceleration_energy",
    "KeyframeMorph",
    "MeshMorph",
    "VertexBlend",
    "morph_between",
    "example_keyframes",
    "example_landmarks",
    "LandmarkMorph",
    "load_keyframes",
    "vertex_weights",
    "write_mesh",
    "write_sequence",
    "export_animation",
    "AnimationExport",
    "morph_targets",
    "MorphTargets",
    "load_shape_keys",
    "load_landmarks",
    "Landmarks",
    "write_tps",
    "write_landmarks_csv",
    "procrustes",
    "Procrustes",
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
    "UnsafeOutputError",
    "EncoderError",
    "Camera",
    "RenderStyle",
    "RenderInfo",
    "render_morph",
    "render_frames",
    "render_still",
]
