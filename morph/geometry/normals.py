"""Area-weighted vertex normals of frames that share faces (what viewers shade with).

The normal of vertex v is the normalised sum of the (unnormalised, so area-weighted) normals
(b - a) × (c - a) of the faces around it. The vertex–face incidence is built once; a stack of
frames costs one sparse product.
"""

from __future__ import annotations

import numpy as np

__all__ = ["VertexNormals"]


class VertexNormals:
    """Vertex normals for meshes with these faces.

    Parameters
    ----------
    faces : ndarray, shape (M, 3)
    n_vertices : int

    Examples
    --------
    >>> import numpy as np
    >>> normals = VertexNormals(np.array([[0, 1, 2]]), 3)
    >>> normals(np.eye(3))[0].round(3)
    array([0.577, 0.577, 0.577])
    """

    def __init__(self, faces: np.ndarray, n_vertices: int):
        import scipy.sparse as sp

        self.faces = np.asarray(faces)
        rows = self.faces.ravel()
        cols = np.repeat(np.arange(len(self.faces)), 3)
        self.incidence = sp.csr_matrix((np.ones(len(rows)), (rows, cols)),
                                       shape=(n_vertices, len(self.faces)))

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Unit normals of one frame (N, 3) or a stack (F, N, 3); zero where a vertex has no
        face of positive area."""
        points = np.asarray(points)
        a, b, c = (points[..., self.faces[:, i], :] for i in range(3))
        face_normals = np.cross(b - a, c - a)  # (..., M, 3)
        lead = face_normals.shape[:-2]
        flat = np.moveaxis(face_normals, -2, 0).reshape(len(self.faces), -1)
        n = np.asarray(self.incidence @ flat).reshape(-1, *lead, 3)
        n = np.moveaxis(n, 0, -2)
        norm = np.linalg.norm(n, axis=-1, keepdims=True)
        return n / np.where(norm > 0, norm, 1.0)
