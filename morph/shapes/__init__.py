"""Meshes and Kendall shapes: keyframe loading, vertex weights, the mesh morph."""

from .analysis import (
    ConvergenceWarning,
    FrechetMean,
    Similarity,
    TangentPCA,
    align,
    distance_matrix,
    frechet_mean,
    shape_distance,
    tangent_pca,
)
from .keyframes import load_keyframes, load_mesh, write_mesh, write_sequence
from .mesh_morph import BASELINES, POSES, MeshMorph, reference_frames
from .span import KeyframeSpan
from .weights import vertex_areas, vertex_weights

__all__ = [
    "shape_distance",
    "distance_matrix",
    "align",
    "Similarity",
    "frechet_mean",
    "FrechetMean",
    "tangent_pca",
    "TangentPCA",
    "ConvergenceWarning",
    "load_keyframes",
    "load_mesh",
    "write_mesh",
    "write_sequence",
    "MeshMorph",
    "reference_frames",
    "BASELINES",
    "POSES",
    "KeyframeSpan",
    "vertex_areas",
    "vertex_weights",
]
