"""One constructor for every morph by method name (what the command line's ``--method`` takes)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..curves import METHODS
from ..errors import InvalidInputError
from ..types import ArrayLike, MeshLike
from .base import KeyframeMorph
from .blend import BLENDS, VertexBlend
from .mesh_morph import MeshMorph

__all__ = ["morph_between", "ALL_METHODS"]

#: Shape-space methods first, then the vertex blends.
ALL_METHODS = METHODS + BLENDS


def morph_between(keyframes: Sequence[MeshLike], faces: ArrayLike | None = None, *,
                  method: str = "optimal", pose: str = "interpolate", space: str = "auto",
                  **options: Any) -> KeyframeMorph:
    """A :class:`MeshMorph` for a shape-space method, a :class:`VertexBlend` for a blend
    (which has neither pose nor space: those are then ignored). Other options as for those
    classes.

    Parameters
    ----------
    keyframes, faces
        As for :class:`MeshMorph`.
    method : str, default: "optimal"
        One of :data:`ALL_METHODS`.
    pose, space : str
        :class:`MeshMorph` only (its defaults: "interpolate", "auto").
    **options
        ``times``, ``closed``, ``weights``, ``tension`` (each class's default when absent).

    Returns
    -------
    KeyframeMorph
    """
    if method in BLENDS:
        return VertexBlend(keyframes, faces, method=method, **options)
    if method in METHODS:
        return MeshMorph(keyframes, faces, method=method, pose=pose, space=space, **options)
    raise InvalidInputError(f"`method` must be one of {', '.join(ALL_METHODS)}, got {method!r}")
