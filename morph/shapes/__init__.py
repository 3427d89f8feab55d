"""Meshes and Kendall shapes: keyframe loading, vertex weights, the mesh morph."""

from .keyframes import load_keyframes, load_mesh, write_mesh, write_sequence
from .mesh_morph import BASELINES, POSES, MeshMorph, reference_frames
from .span import KeyframeSpan
from .weights import vertex_areas, vertex_weights

__all__ = [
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
