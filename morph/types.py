"""Type aliases of the public API (for annotations; nothing here runs)."""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any, TypeAlias

from numpy.typing import ArrayLike

__all__ = ["ArrayLike", "PathLike", "MeshLike", "Weights", "Shapes"]

#: A file path.
PathLike: TypeAlias = str | os.PathLike
#: A mesh or a configuration of points: a path, a ``trimesh.Trimesh``, a ``pyvista.PolyData`` or
#: an (N, 3) / (k, m) array.
MeshLike: TypeAlias = PathLike | ArrayLike | Any
#: Vertex weights: "area", "uniform", an array of N non-negative numbers, or None (the default).
Weights: TypeAlias = str | ArrayLike | None
#: Several meshes or configurations.
Shapes: TypeAlias = Iterable[MeshLike]
