"""``MeshMorph``: the mesh morphs' common type, and their factory by space.

``MeshMorph(keyframes, ..., space="kendall")`` makes a
:class:`~morph.morphs.kendall.KendallMorph` (shape space: global similarity removed) and
``space="deformation"`` a :class:`~morph.morphs.deformation_morph.DeformationMorph` (per-face
rotations and stretches, for articulated motion). Both are instances of :class:`MeshMorph`.

``space="auto"`` (the default) is the deformation space wherever it accepts the keyframes,
else Kendall's, and says why in ``space_reason``. Measured on eight captured animations at
26 keyframe spacings (``benchmarks/RESULTS.md``, "Captured motion"), held-out frames: the
deformation space is within 2% of the best of linear, vertex spline, Kendall and deformation
in 16 configurations (Kendall: 13), 4.9% behind the best on average (geometric mean;
Kendall: 5.9%), at most 24% behind (Kendall: 53%), and its edge-length error is the best's
(Kendall: 1.7x). Kendall's space is chosen when the deformation space refuses: faces that
turn by nearly a half-turn between keyframes, or that collapse, over more than 1% of the
area. Its one measured loss: a melting horse (non-articulated), 14-24% behind Kendall.
"""

from __future__ import annotations

import abc
import os
from collections.abc import Iterable

from ..errors import DeformationSpaceError, InvalidInputError
from .deformation_morph import DeformationMorph
from .kendall import KendallMorph
from .pose import POSES

__all__ = ["MeshMorph", "SPACES", "SPACE_OPTIONS", "POSES", "REFUSED"]

#: The spaces, and the class of each.
SPACE_CLASSES = {"kendall": KendallMorph, "deformation": DeformationMorph}
SPACES = tuple(SPACE_CLASSES)
#: What ``space=`` takes: a space, or "auto" (the default; see the module docstring).
SPACE_OPTIONS = ("auto", *SPACES)
#: How ``space_reason`` begins when ``space="auto"`` fell back to Kendall's space.
REFUSED = "the deformation space refuses these keyframes: "


class MeshMorph(abc.ABC):  # noqa: B024 - a factory and a type, no abstract methods
    """A C1 morph between keyframe meshes that share connectivity, in the space ``space``.

    Parameters
    ----------
    keyframes : sequence
        Paths, trimesh / pyvista meshes or (N, 3) vertex arrays (see
        :func:`~morph.io.load_keyframes`).
    faces : array_like, shape (M, 3), optional
        Needed when the keyframes are plain arrays.
    space : {"auto", "kendall", "deformation"}, default: "auto"
        Kendall shape space (:class:`~morph.morphs.kendall.KendallMorph`), the deformation
        space (:class:`~morph.morphs.deformation_morph.DeformationMorph`), or "auto": the
        deformation space where it accepts the keyframes, else Kendall's (see the module
        docstring); the morph's ``space_reason`` says which and why.
    **options
        ``times``, ``method``, ``closed``, ``weights``, ``pose``, ``tension``: see
        :class:`~morph.morphs.kendall.KendallMorph`.

    Examples
    --------
    >>> from morph import MeshMorph, example_keyframes
    >>> m = MeshMorph.from_files(example_keyframes("tube"))
    >>> type(m).__name__, isinstance(m, MeshMorph)
    ('DeformationMorph', True)
    >>> m.frames(m.sample_times(60)).shape
    (60, 3074, 3)
    """

    def __new__(cls, keyframes, faces=None, *, space: str = "auto", **options):
        if space not in SPACE_OPTIONS:
            raise InvalidInputError(
                f"`space` must be one of {', '.join(SPACE_OPTIONS)}, got {space!r}")
        if space != "auto":
            morph = SPACE_CLASSES[space](keyframes, faces, **options)
            morph.space_reason = "asked for"
            return morph
        keyframes = list(keyframes)  # read twice if the deformation space refuses
        try:
            morph = DeformationMorph(keyframes, faces, **options)
        except DeformationSpaceError as exc:  # the deformation space's own refusals only
            morph = KendallMorph(keyframes, faces, **options)
            morph.space_reason = f"{REFUSED}{exc}"
            return morph
        morph.space_reason = ("the deformation space accepts the keyframes: "
                              + morph.deformation.acceptance)
        return morph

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
