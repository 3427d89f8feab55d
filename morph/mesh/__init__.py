"""Meshes: keyframe I/O, vertex weights, and the morphs (shape space and vertex blends)."""

from .blend import BLENDS, VertexBlend
from .export import ANIMATION_SUFFIXES, AnimationExport, export_animation
from .factory import ALL_METHODS, morph_between
from .frames import MAX_FRAMES, WEIGHTS, KeyframeMorph
from .gltf import write_gltf
from .gltf_reader import load_shape_keys
from .io import (
    EXAMPLE_SETS,
    LANDMARK_SETS,
    MESH_SUFFIXES,
    TextureCoordinates,
    as_float_array,
    example_keyframes,
    example_landmarks,
    is_mesh_like,
    keyframe_has_normals,
    keyframe_texture,
    load_keyframes,
    load_mesh,
    open_sequence,
    write_mesh,
    write_sequence,
)
from .landmark_morph import LandmarkMorph, load_links
from .landmarks import (
    LANDMARK_SUFFIXES,
    Landmarks,
    is_landmark_file,
    load_landmarks,
    write_landmarks_csv,
    write_tps,
)
from .morph import POSES, SPACES, MeshMorph, align_in_sequence
from .normals import VertexNormals
from .targets import TARGET_KINDS, MorphTargets, morph_targets
from .usd import write_usd
from .weights import vertex_areas, vertex_weights

__all__ = ["KeyframeMorph", "MeshMorph", "VertexBlend", "morph_between", "ALL_METHODS", "BLENDS",
           "POSES", "SPACES", "WEIGHTS", "MAX_FRAMES", "load_keyframes", "load_mesh", "write_mesh",
           "write_sequence", "open_sequence", "is_mesh_like", "as_float_array",
           "example_keyframes", "EXAMPLE_SETS", "MESH_SUFFIXES", "vertex_areas", "vertex_weights",
           "VertexNormals", "MorphTargets", "morph_targets", "TARGET_KINDS", "export_animation",
           "AnimationExport", "ANIMATION_SUFFIXES", "write_gltf", "load_shape_keys", "write_usd",
           "keyframe_texture", "TextureCoordinates", "keyframe_has_normals", "Landmarks",
           "load_landmarks", "write_tps", "write_landmarks_csv", "LANDMARK_SUFFIXES",
           "is_landmark_file", "example_landmarks", "LANDMARK_SETS", "LandmarkMorph",
           "load_links", "align_in_sequence"]
