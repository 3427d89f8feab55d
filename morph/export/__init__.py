"""Animation files for other tools: glTF morph-target animations and USD point caches, and the
morph targets they carry."""

from .animation import ANIMATION_SUFFIXES, AnimationExport, export_animation, export_morph
from .gltf import write_gltf
from .targets import TARGET_KINDS, MorphTargets, morph_targets
from .usd import USD_SUFFIXES, write_usd

__all__ = ["export_morph", "export_animation", "AnimationExport", "ANIMATION_SUFFIXES",
           "MorphTargets", "morph_targets", "TARGET_KINDS", "write_gltf", "write_usd",
           "USD_SUFFIXES"]
