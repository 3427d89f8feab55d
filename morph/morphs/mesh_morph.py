"""``MeshMorph``: the mesh morphs' common type, and their factory by space.

``MeshMorph(keyframes, ..., space="kendall")`` makes a
:class:`~morph.morphs.kendall.KendallMorph` (shape space: global similarity removed) and
``space="deformation"`` a :class:`~morph.morphs.deformation_morph.DeformationMorph` (per-face
rotations and stretches, for articulated motion). Both are instances of :class:`MeshMorph`.
"""

from __future__ import annotations

import abc
import os
from collections.abc import Iterable

from ..errors import InvalidInputError
from .deformation_morph import DeformationMorph
from .kendall import KendallMorph
from .pose import POSES

__all__ = ["MeshMorph", "SPACES", "POSES"]

#: The spaces, and the class of each.
SPACE_CLASSES = {"kendall": KendallMorph, "deformation": DeformationMorph}
SPACES = tuple(SPACE_CLASSES)


class MeshMorph(abc.ABC):  # noqa: B024 - a factory and a type, no abstract methods
    """A C1 morph between keyframe meshes that share connectivity, in the space ``space``.

    Parameters
    ----------
    keyframes : sequence
        Paths, trimesh / pyvista meshes or (N, 3) vertex arrays (see
        :func:`~morph.io.load_keyframes`).
    faces : array_like, shape (M, 3), optional
        Needed when the keyframes are plain arrays.
    space : {"kendall", "deformation"}, default: "kendall"
        Kendall shape space (:class:`~morph.morphs.kendall.KendallMorph`) or the deformation
        space (:class:`~morph.morphs.deformation_morph.DeformationMorph`).
    **options
        ``times``, ``method``, ``closed``, ``weights``, ``pose``, ``tension``: see
        :class:`~morph.morphs.kendall.KendallMorph`.

    Examples
    --------
    >>> from morph import MeshMorph, example_keyframes
    >>> m = MeshMorph.from_files(example_keyframes("tube"))
    >>> type(m).__name__, isinstance(m, MeshMorph)
    ('KendallMorph', True)
    >>> m.frames(m.sample_times(60)).shape
    (60, 3074, 3)
    """

    def __new__(cls, keyframes, faces=None, *, space: str = "kendall", **options):
        if space not in SPACE_CLASSES:
            raise InvalidInputError(f"`space` must be one of {', '.join(SPACES)}, got {space!r}")
        return SPACE_CLASSES[space](keyframes, faces, **options)

    @classmethod
    def from_files(cls, paths: Iterable[str | os.PathLike], **options):
        """The morph of keyframe files, in order (``space=`` and the options as above).

        Parameters
        ----------
        paths : iterable of paths
        **options

        Returns
        -------
        KendallMorph or DeformationMorph
        """
        return cls(list(paths), **options)


for _space_class in SPACE_CLASSES.values():
    MeshMorph.register(_space_class)
