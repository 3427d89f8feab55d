"""morph: C1 piecewise-Bézier morphs of meshes and landmarks in shape space.

The top level holds what most scripts need: the morphs, the interpolation core, the manifolds,
the loaders, the shape analysis, and rendering and export of a morph. Everything else is in its
layer's namespace, each importing only from those before it in this list:

:mod:`morph.errors` (every exception type) → :mod:`morph.manifolds` (exp/log/inner/dist per
space) → :mod:`morph.curves` (geodesic de Casteljau, C1 composite curves) →
:mod:`morph.geometry` (vertex weights, normals, edges) → :mod:`morph.io` (mesh, glTF and
landmark files, the bundled examples) → :mod:`morph.morphs` (the morphs) →
:mod:`morph.analysis` (distances, means, modes, Procrustes) → :mod:`morph.export` (glTF and USD
animations) → :mod:`morph.render` (scenes, writers, plots) → :mod:`morph.cli`.
:mod:`morph.paper` holds the 2014 paper's examples and figures.

Examples
--------
>>> from morph import MeshMorph, example_keyframes
>>> m = MeshMorph.from_files(example_keyframes("tube"))
>>> m.frames(m.sample_times(5)).shape
(5, 3074, 3)
"""

from .analysis import align, distance_matrix, frechet_mean, procrustes, shape_distance, tangent_pca
from .curves import PiecewiseBezier, interpolate
from .export import export_morph
from .io import example_keyframes, example_landmarks, load_keyframes, load_landmarks
from .manifolds import SO3, SPD, Euclidean, KendallShapes, Power, Sphere
from .morphs import KeyframeMorph, LandmarkMorph, MeshMorph, VertexBlend, morph_between
from .render import render_morph

__version__ = "0.1.0"

__all__ = [
    # the morphs
    "MeshMorph", "VertexBlend", "LandmarkMorph", "KeyframeMorph", "morph_between",
    # the interpolation core and its manifolds
    "interpolate", "PiecewiseBezier", "Euclidean", "Sphere", "SO3", "KendallShapes", "SPD",
    "Power",
    # inputs
    "load_keyframes", "load_landmarks", "example_keyframes", "example_landmarks",
    # shape analysis
    "shape_distance", "distance_matrix", "align", "frechet_mean", "tangent_pca", "procrustes",
    # outputs
    "render_morph", "export_morph",
]
