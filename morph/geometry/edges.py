"""Edges of a triangle mesh and how much their lengths change between keyframes."""

from __future__ import annotations

import numpy as np

__all__ = ["unique_edges", "edge_length_spread"]


def unique_edges(faces: np.ndarray) -> np.ndarray:
    """The undirected edges of triangles, each once, as sorted vertex pairs.

    Parameters
    ----------
    faces : ndarray, shape (M, 3)

    Returns
    -------
    ndarray of int, shape (E, 2)
    """
    faces = np.asarray(faces)
    e = np.r_[faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]
    return np.unique(np.sort(e, axis=1), axis=0)


def edge_length_spread(vertices, faces: np.ndarray) -> np.ndarray:
    r"""Mean relative change of the edge lengths of each keyframe against the first, with the
    overall scale removed: :math:`\operatorname{mean}_e |r_e / \operatorname{median}(r) - 1|`,
    :math:`r_e = l_e / l_e^{(0)}` (a keyframe that only grows is not a deformation). Edges of
    zero length in the first keyframe are left out.

    Parameters
    ----------
    vertices : sequence of ndarray, each (N, 3)
    faces : ndarray, shape (M, 3)

    Returns
    -------
    ndarray, shape (K,)
        0 for the first keyframe; about 0.01 for articulated motion, more when parts stretch.

    Examples
    --------
    >>> import numpy as np
    >>> v = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> edge_length_spread([v, 2 * v], np.array([[0, 1, 2]]))
    array([0., 0.])
    """
    e = unique_edges(faces)
    lengths = np.stack([np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1) for v in vertices])
    keep = lengths[0] > 0
    ratio = lengths[:, keep] / lengths[0, keep]
    ratio /= np.median(ratio, axis=1, keepdims=True)
    return np.abs(ratio - 1).mean(axis=1)
