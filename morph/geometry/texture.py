"""Texture coordinates of a mesh, split at seams.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["TextureCoordinates"]


@dataclass(frozen=True)
class TextureCoordinates:
    """Texture coordinates of a mesh, split at seams (a vertex with several coordinates).

    Attributes
    ----------
    vertex : ndarray of int, shape (S,)
        The mesh vertex of each split vertex (S >= N; S = N without seams).
    uv : ndarray, shape (S, 2)
        Origin at the bottom left, as in OBJ and PLY.
    faces : ndarray of int, shape (M, 3)
        The mesh's faces over the split vertices (same order).
    """

    vertex: np.ndarray
    uv: np.ndarray
    faces: np.ndarray

    @property
    def per_vertex(self) -> np.ndarray | None:
        """(N, 2) coordinates, one per mesh vertex, or None when there are seams."""
        if len(self.vertex) == int(self.vertex.max()) + 1 and np.array_equal(
                self.vertex, np.arange(len(self.vertex))):
            return self.uv
        return None
