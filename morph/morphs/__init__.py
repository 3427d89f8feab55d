"""The morphs: curves through keyframes in a space, evaluated as frames.

:class:`KeyframeMorph` is the interface; :class:`MeshMorph` interpolates meshes in Kendall
shape space or in the deformation space, :class:`VertexBlend` blends vertex positions (the
baseline), :class:`LandmarkMorph` morphs landmark configurations; :func:`morph_between` picks
one by method.
"""

from .base import MAX_FRAMES, WEIGHTS, KeyframeMorph
from .blend import BLENDS, VertexBlend
from .factory import ALL_METHODS, morph_between
from .landmark import LandmarkMorph
from .mesh_morph import POSES, SPACES, MeshMorph

__all__ = ["KeyframeMorph", "MeshMorph", "VertexBlend", "LandmarkMorph", "morph_between",
           "ALL_METHODS", "BLENDS", "POSES", "SPACES", "WEIGHTS", "MAX_FRAMES"]
