"""Numeric arrays as the library takes them: real, finite where it matters, float64, with a
message naming the argument; and what counts as a mesh."""

from __future__ import annotations

import os

import numpy as np

from ..errors import InvalidInputError
from ..types import ArrayLike

__all__ = ["as_float_array", "is_mesh_like"]


def as_float_array(item: ArrayLike, label: str,
                   error: type[Exception] = InvalidInputError) -> np.ndarray:
    """A real numeric array as float64; raise ``error`` (naming ``label``) on complex, boolean,
    object or string data, or on an empty array.

    Parameters
    ----------
    item : array_like
    label : str
        Names the input in the message.
    error : exception type, default: InvalidInputError

    Returns
    -------
    ndarray
    """
    try:
        raw = np.asarray(item)
    except (TypeError, ValueError):
        raw = None
    if raw is None or raw.dtype.kind not in "iuf":
        kind = "no array" if raw is None else f"{raw.dtype} data"
        raise error(f"{label}: expected real numbers (vertex coordinates), got {kind}")
    if raw.size == 0:
        raise error(f"{label}: the array is empty")
    return raw.astype(float)


def is_mesh_like(item) -> bool:
    """Whether ``item`` is a mesh (a path, a ``trimesh.Trimesh``, a ``pyvista.PolyData``)
    rather than a plain array of points.

    Parameters
    ----------
    item : object

    Returns
    -------
    bool
    """
    return (isinstance(item, str | os.PathLike)
            or (hasattr(item, "vertices") and hasattr(item, "faces"))
            or (hasattr(item, "points") and hasattr(item, "faces") and hasattr(item, "n_cells")))
