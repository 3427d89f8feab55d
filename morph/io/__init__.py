"""Files in and out: keyframe meshes (OBJ/PLY/OFF/glTF) and mesh sequences, glTF shape keys,
landmark files (TPS, NTS, CSV/TSV), the bundled examples, and the coercion of every input the
library takes (arrays, meshes, paths)."""

from .arrays import as_float_array, is_mesh_like
from .examples import EXAMPLE_SETS, LANDMARK_SETS, example_keyframes, example_landmarks
from .gltf import GLTF_SUFFIXES, WeightAnimation, load_shape_keys, load_weight_animation, read_gltf
from .inputs import as_shapes, landmark_shapes, shape_space
from .landmarks import (
    LANDMARK_SUFFIXES,
    Landmarks,
    is_landmark_file,
    load_groups,
    load_landmarks,
    load_links,
    write_landmarks_csv,
    write_tps,
)
from .meshes import (
    MESH_SUFFIXES,
    keyframe_files,
    keyframe_has_normals,
    keyframe_texture,
    load_keyframes,
    load_mesh,
    open_sequence,
    write_mesh,
    write_sequence,
)

__all__ = ["load_keyframes", "keyframe_files", "load_mesh", "write_mesh", "write_sequence",
           "open_sequence",
           "keyframe_texture", "keyframe_has_normals", "MESH_SUFFIXES", "load_shape_keys",
           "load_weight_animation", "WeightAnimation", "read_gltf", "GLTF_SUFFIXES",
           "Landmarks", "load_landmarks", "load_links", "load_groups", "write_tps",
           "write_landmarks_csv",
           "is_landmark_file", "LANDMARK_SUFFIXES", "example_keyframes", "example_landmarks",
           "EXAMPLE_SETS", "LANDMARK_SETS", "as_float_array", "is_mesh_like", "as_shapes",
           "shape_space", "landmark_shapes"]
