"""The morphs: curves through keyframes in a space, evaluated as frames.

:class:`KeyframeMorph` is the interface. :class:`MeshMorph` interpolates meshes in Kendall
shape space (:class:`KendallMorph`) or in the deformation space (:class:`DeformationMorph`);
:class:`VertexBlend` blends vertex positions (the baseline); :class:`LandmarkMorph` morphs
landmark configurations; :func:`morph_between` picks one by method. :class:`SpanMorph` and
:class:`BlendMorph` say what structure a morph offers an exporter.
"""

from .base import MAX_FRAMES, WEIGHTS, KeyframeMorph
from .blend import BLENDS, VertexBlend
from .deformation_morph import DeformationMorph
from .factory import ALL_METHODS, morph_between
from .kendall import KendallMorph
from .landmark import LandmarkMorph
from .mesh_morph import POSES, SPACES, MeshMorph
from .protocols import BlendMorph, SpanMorph

__all__ = ["KeyframeMorph", "MeshMorph", "KendallMorph", "DeformationMorph", "VertexBlend",
           "LandmarkMorph", "morph_between", "SpanMorph", "BlendMorph",
           "ALL_METHODS", "BLENDS", "POSES", "SPACES", "WEIGHTS", "MAX_FRAMES"]
