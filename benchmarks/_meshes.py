"""Large procedural keyframe sets for the benchmarks (analytic bends of a capped tube)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "meshes"))
from generate import capped_tube  # noqa: E402


def tube_keyframes(n_vertices: int, n_keyframes: int, seed: int = 0):
    """n_keyframes bent, twisted, moved and turned copies of a tube with ~n_vertices vertices."""
    n_around = max(8, int(np.sqrt(n_vertices / 1.6)))
    n_along = max(4, (n_vertices - 2) // n_around)
    v, f = capped_tube(n_around=n_around, n_along=n_along, length=3.0)
    rng = np.random.default_rng(seed)
    keys = []
    z = v[:, 2] / 3.0
    for _ in range(n_keyframes):
        angle, twist = rng.uniform(-1.5, 1.5), rng.uniform(-1, 1)
        bend = Rotation.from_rotvec(np.c_[np.zeros_like(z), angle * z, twist * z])
        if abs(angle) < 1e-9:
            spine = np.c_[np.zeros((len(z), 2)), 3.0 * z]
        else:
            rad = 3.0 / angle
            spine = np.c_[rad * (1 - np.cos(angle * z)), np.zeros_like(z), rad * np.sin(angle * z)]
        local = np.c_[v[:, :2] * (1 + 0.2 * rng.uniform(-1, 1) * np.sin(np.pi * z))[:, None],
                      np.zeros_like(z)]
        world = Rotation.from_rotvec(rng.normal(size=3) * 0.8)
        keys.append(world.apply(spine + bend.apply(local)) + rng.normal(size=3))
    return keys, f
