"""Example data in the spirit of the 2014 paper and slides: R^2, S^2, SO(3) and planar shapes.

Used by the tests (energy ranking), ``benchmarks/bench_energy.py`` and the figure script
``examples/paper_figures.py``.
"""

from __future__ import annotations

import numpy as np

from ..manifolds import SO3, Euclidean, KendallShapes, Manifold, Sphere
from ..manifolds.so3 import rotvec_to_matrix

__all__ = ["paper_examples"]


def _euler_xyz(angles: np.ndarray) -> np.ndarray:
    """Rotation matrices R = Rx(a) Ry(b) Rz(c) (extrinsic x, y, z as scipy's 'xyz')."""
    eye = np.eye(3)
    out = []
    for a, b, c in angles:
        out.append(rotvec_to_matrix(c * eye[2]) @ rotvec_to_matrix(b * eye[1])
                   @ rotvec_to_matrix(a * eye[0]))
    return np.stack(out)


def paper_examples() -> dict[str, tuple[Manifold, np.ndarray]]:
    """Named (manifold, data points) pairs.

    - ``"R2"``: the R^2 data of Gousenbourger's toolbox (manint): (0,0), (1,0), (1,1), (2,1),
      (2,2), (3,2).
    - ``"S2"``: Bergmann & Gousenbourger (2018), Sec. 5.2: (0,0,1), (0,-1,0), (-1,0,0), (0,0,-1).
    - ``"SO3"``: five attitudes of a rigid body turning about changing axes.
    - ``"shapes"``: five planar pentagons (a "house" deforming), in Kendall's space of 5 points.
    """
    r2 = np.array([[0, 0], [1, 0], [1, 1], [2, 1], [2, 2], [3, 2.0]])
    s2 = np.array([[0, 0, 1], [0, -1, 0], [-1, 0, 0], [0, 0, -1.0]])
    angles = np.array([[0, 0, 0], [0.9, 0.2, 0], [1.2, 1.4, 0.3], [0.4, 2.2, 1.0],
                       [0.0, 2.6, 2.2]])
    so3 = _euler_xyz(angles)
    k = KendallShapes(5, ambient_dim=2)
    base = np.array([[0, 0], [2, 0], [2, 1], [1, 2], [0, 1.0]])
    shapes = np.stack([k.project(base + np.array([[0, 0], [0, 0], [a, 0], [0, a], [-a, a / 2]]))
                       for a in (0.0, 0.8, -0.3, 1.2, 0.2)])
    return {"R2": (Euclidean(2), r2), "S2": (Sphere(2), s2), "SO3": (SO3(), so3),
            "shapes": (k, shapes)}
