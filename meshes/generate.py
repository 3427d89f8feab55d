"""Generate the example keyframe sets in this folder (reproducible: no randomness, fixed sizes).

    python meshes/generate.py [SET ...]

Two procedurally built meshes, posed into keyframes with libigl's ARAP (as-rigid-as-possible)
deformation driven by a handful of handle vertices:

- ``tube/``: a capped tube (3,074 vertices) that bends into an arc, an S and a twist.
- ``starfish/``: a five-armed star (2,562 vertices) whose arms lift and curl, while the whole
  body also travels, grows and turns by 110 degrees between keyframes (330 degrees in all).
- ``limb/``: an articulated limb (a tube with two joints, 3,074 vertices) that folds and
  unfolds: the articulated motion of the deformation space. ``limb_pose(tau)`` gives the pose
  at any phase, so benchmarks can compare morphs with the true in-betweens.

All keyframes of a set share vertex order and faces. Files are binary PLY, y up.

And one landmark set (2-D, TPS, as geometric morphometrics digitises photographs):

- ``fish/``: 20 outline landmarks of a swimming fish in five photographs (``fish.tps``), with
  the links of the outline (``fish-links.txt``).
"""

from __future__ import annotations

from pathlib import Path

import igl
import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

HERE = Path(__file__).resolve().parent


def capped_tube(n_around: int = 48, n_along: int = 64, radius: float = 0.3, length: float = 3.0):
    """Vertices and faces of a closed tube along z, from z = 0 to z = length."""
    phi = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    z = np.linspace(0, length, n_along)
    ring = np.c_[radius * np.cos(phi), radius * np.sin(phi)]
    v = np.concatenate([np.c_[ring, np.full(n_around, zi)] for zi in z])
    v = np.vstack([v, [0, 0, 0], [0, 0, length]])
    faces = []
    for i in range(n_along - 1):
        for j in range(n_around):
            a, b = i * n_around + j, i * n_around + (j + 1) % n_around
            c, d = a + n_around, b + n_around
            faces += [[a, b, d], [a, d, c]]
    bottom, top = len(v) - 2, len(v) - 1
    last = (n_along - 1) * n_around
    for j in range(n_around):
        faces.append([bottom, (j + 1) % n_around, j])
        faces.append([top, last + j, last + (j + 1) % n_around])
    return v, np.array(faces, dtype=np.int64)


def starfish(arms: int = 5):
    """A flat five-armed star from a subdivided icosahedron."""
    sphere = trimesh.creation.icosphere(subdivisions=4)
    v = np.asarray(sphere.vertices, dtype=float)
    phi = np.arctan2(v[:, 1], v[:, 0])
    bump = np.maximum(0.0, np.cos(arms * phi / 2) ** 2) ** 4
    r = 0.55 + 1.45 * bump
    v = np.c_[v[:, 0] * r, v[:, 1] * r, v[:, 2] * 0.28 * (1.2 - 0.5 * bump)]
    return v, np.asarray(sphere.faces, dtype=np.int64)


def arap(v, f, handles, targets, iterations: int = 60, start=None):
    """ARAP deformation of (v, f) moving the handle vertices to targets, from ``start``
    (default: the rest mesh)."""
    data = igl.ARAPData()
    data.max_iter = iterations
    b = np.asarray(handles, dtype=np.int32)
    igl.arap_precomputation(v, f, 3, b, data)
    start = v.copy() if start is None else np.ascontiguousarray(start, dtype=float)
    return igl.arap_solve(np.asarray(targets, dtype=float), data, start)


def tube_keyframes():
    v, f = capped_tube()
    length = 3.0
    z = v[:, 2]
    base = np.flatnonzero(z < 1e-9)
    tip = np.flatnonzero(z > length - 1e-9)
    mid = np.flatnonzero(np.abs(z - z[np.argmin(np.abs(z - length / 2))]) < 1e-9)
    handles = np.r_[base, mid, tip]

    def pose(mid_shift, tip_rot, tip_pos, mid_rot=(0, 0, 0)):
        rm, rt = Rotation.from_rotvec(mid_rot), Rotation.from_rotvec(tip_rot)
        mid_c = np.array([0, 0, length / 2])
        targets = np.r_[v[base],
                        rm.apply(v[mid] - mid_c) + mid_c + mid_shift,
                        rt.apply(v[tip] - [0, 0, length]) + tip_pos]
        return arap(v, f, handles, targets)

    keys = [
        v.copy(),
        # arc: the tip turns 90 degrees and comes down to the side
        pose([0.5, 0, -0.15], [0, np.pi / 2, 0], [1.9, 0, 1.9], [0, np.pi / 4, 0]),
        # S: middle to one side, tip back over the base
        pose([0.7, 0, -0.1], [0, 0, 0], [0, 0, 2.9], [0, -0.5, 0]),
        # twist and lean: tip turned 150 degrees about the axis, leaning in y
        pose([0, 0.35, 0], [0, 0, 2.6], [0, 0.9, 2.8], [0, 0, 1.2]),
    ]
    return keys, f


def starfish_keyframes():
    v, f = starfish()
    r = np.hypot(v[:, 0], v[:, 1])
    phi = np.arctan2(v[:, 1], v[:, 0])
    arm_dirs = np.arange(5) * 2 * np.pi / 5
    tips = [np.flatnonzero((r > 1.75) & (np.abs(np.angle(np.exp(1j * (phi - a)))) < 0.12))
            for a in arm_dirs]
    centre = np.flatnonzero(r < 0.25)
    handles = np.concatenate([centre, *tips])

    def pose(lifts, curls):
        targets = [v[centre]]
        for a, idx, lift, curl in zip(arm_dirs, tips, lifts, curls, strict=True):
            radial = np.array([np.cos(a), np.sin(a), 0.0])
            # curl: the tip swings up and inwards about the arm's tangent axis
            axis = np.array([-np.sin(a), np.cos(a), 0.0])
            pivot = 0.9 * radial
            rot = Rotation.from_rotvec(-curl * axis)
            targets.append(rot.apply(v[idx] - pivot) + pivot + [0, 0, lift])
        return arap(v, f, handles, np.concatenate(targets))

    shapes = [
        v.copy(),
        pose([0.6, 0.0, 0.6, 0.0, 0.0], [0.6, 0, 0.6, 0, 0]),
        pose([0.0, 0.5, 0.0, 0.5, 0.8], [0, 1.0, 0, 1.0, 1.2]),
        pose([0.3, 0.3, 0.3, 0.3, 0.3], [0.9, 0.9, 0.9, 0.9, 0.9]),
        pose([-0.4, 0.2, 0.7, -0.2, 0.1], [-0.3, 0.4, 1.1, -0.2, 0.5]),
    ]
    # Travel, grow and turn: 110 degrees about a tilted axis between consecutive keyframes.
    axis = np.array([0.3, 1.0, 0.4]) / np.linalg.norm([0.3, 1.0, 0.4])
    keys = []
    for j, s in enumerate(shapes):
        rot = Rotation.from_rotvec(np.deg2rad(110 * j) * axis)
        scale = [1.0, 1.25, 1.5, 1.3, 1.1][j]
        shift = np.array([1.2 * np.cos(j * 1.2), 0.8 * np.sin(j * 1.2), 0.3 * j])
        keys.append(scale * rot.apply(s) + shift)
    return keys, f


#: The limb's joint angles (radians) at phase tau in [0, 1]: both joints fold and unfold.
def limb_angles(tau: float) -> tuple[float, float]:
    return 1.9 * np.sin(np.pi * tau) ** 2, 1.4 * np.sin(1.5 * np.pi * tau)


def limb_pose(tau: float, v=None, f=None):
    """The limb at phase tau: ARAP with rigid handle rings on each segment of a two-joint tube
    (joints at z = 1 and z = 2), turned about the y axis by the joint angles."""
    if v is None:
        v, f = capped_tube(n_around=32, n_along=96, radius=0.18, length=3.0)
    a1, a2 = limb_angles(tau)
    z = v[:, 2]
    rings = {zc: np.flatnonzero(np.abs(z - z[np.argmin(np.abs(z - zc))]) < 1e-9)
             for zc in (0.0, 0.7, 1.3, 1.7, 2.3, 3.0)}
    r1 = Rotation.from_rotvec([0, a1, 0])
    r2 = r1 * Rotation.from_rotvec([0, a2, 0])
    j1 = np.array([0, 0, 1.0])
    j2 = j1 + r1.apply([0, 0, 1.0])
    def segments(p):  # each segment moved rigidly: the base, the middle, the end
        return [p, r1.apply(p - [0, 0, 1.0]) + j1, r2.apply(p - [0, 0, 2.0]) + j2]

    handles = np.concatenate(list(rings.values()))
    seg = np.searchsorted([1.0, 2.0], v[handles, 2])
    targets = np.choose(seg[:, None], segments(v[handles]))
    # Start ARAP from a smooth skinning of the three rigid segments (from the rest mesh, large
    # turns fall into folded local minima).
    w1 = np.clip((z - 0.7) / 0.6, 0, 1)
    w2 = np.clip((z - 1.7) / 0.6, 0, 1)
    base, middle, end = segments(v)
    start = (1 - w1)[:, None] * base + (w1 - w2)[:, None] * middle + w2[:, None] * end
    return arap(v, f, handles, targets, start=start), f


#: Phases of the limb's keyframes.
LIMB_TIMES = (0.0, 0.25, 0.5, 0.75, 1.0)


def limb_keyframes():
    keys = [limb_pose(tau)[0] for tau in LIMB_TIMES]
    return keys, limb_pose(0.0)[1]


#: Built z-up, written y-up (the OBJ convention, the renderer's default): (x, y, z) -> (x, z, -y).
Y_UP = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])


def write(name: str, keys, faces) -> None:
    folder = HERE / name
    folder.mkdir(exist_ok=True)
    for old in folder.glob(f"{name}-*.ply"):
        old.unlink()
    for j, v in enumerate(keys, start=1):
        mesh = trimesh.Trimesh(vertices=v @ Y_UP, faces=faces, process=False)
        mesh.export(folder / f"{name}-{j}.ply", encoding="binary")
    print(f"{name}: {len(keys)} keyframes, {len(keys[0])} vertices, {len(faces)} faces")


def fish_landmarks():
    """A 2-D landmark set, as digitised from photographs: 20 landmarks on the outline of a fish
    that swims (its tail sweeps, the body flexes, the mouth opens), each specimen turned, scaled
    and moved as a photograph would be; and the links of its outline."""
    top = [(-3.0, 0.0), (-2.6, 0.45), (-1.8, 0.85), (-0.8, 1.05), (-0.2, 1.5), (0.3, 1.0),
           (1.2, 0.75), (2.0, 0.35), (2.6, 0.25), (3.4, 1.0), (3.1, 0.0)]
    bottom = [(3.4, -1.0), (2.6, -0.25), (2.0, -0.35), (1.0, -0.8), (0.2, -0.95), (-0.6, -1.0),
              (-1.6, -0.85), (-2.5, -0.45), (-2.9, -0.1)]
    base = np.array(top + bottom)
    tail = [0.0, 0.55, -0.35, 0.75, 0.1]
    flex = [0.0, 0.25, -0.15, 0.3, 0.05]
    mouth = [0.0, 0.1, 0.2, 0.05, 0.15]
    turn = [0.0, 0.35, -0.25, 0.6, 1.1]
    scale = [100.0, 110.0, 95.0, 120.0, 105.0]
    shift = [(450.0, 300.0), (470.0, 320.0), (430.0, 310.0), (480.0, 290.0), (460.0, 330.0)]
    configs = []
    for j in range(5):
        x = base.copy()
        x[:, 1] += flex[j] * (x[:, 0] / 3.0) ** 2  # the body bends
        behind = x[:, 0] > 2.0  # the tail turns about its root
        a = tail[j] * np.clip((x[behind, 0] - 2.0) / 1.4, 0, 1)
        u, v = x[behind, 0] - 2.0, x[behind, 1]
        x[behind] = np.c_[2.0 + u * np.cos(a) - v * np.sin(a), u * np.sin(a) + v * np.cos(a)]
        x[[1, -1], 1] += np.array([1.0, -1.0]) * mouth[j]  # the jaws part
        c, s = np.cos(turn[j]), np.sin(turn[j])
        configs.append(scale[j] * x @ np.array([[c, s], [-s, c]]) + shift[j])
    n = len(base)
    links = [(i + 1, (i + 1) % n + 1) for i in range(n)]
    return np.stack(configs), links


def write_landmark_set(name: str, configs, links) -> None:
    folder = HERE / name
    folder.mkdir(exist_ok=True)
    parts = []
    for j, x in enumerate(configs, start=1):
        parts.append(f"LM={len(x)}")
        parts += [f"{a:.3f} {b:.3f}" for a, b in x]
        parts.append(f"ID={name}-{j}")
    (folder / f"{name}.tps").write_text("\n".join(parts) + "\n")
    (folder / f"{name}-links.txt").write_text("".join(f"{a} {b}\n" for a, b in links))
    print(f"{name}: {len(configs)} specimens of {configs.shape[1]} landmarks")


SETS = {"tube": tube_keyframes, "starfish": starfish_keyframes, "limb": limb_keyframes}
LANDMARK_SETS = {"fish": fish_landmarks}


def main(names=None) -> None:
    import sys

    for name in names or sys.argv[1:] or [*SETS, *LANDMARK_SETS]:
        if name in LANDMARK_SETS:
            write_landmark_set(name, *LANDMARK_SETS[name]())
        else:
            write(name, *SETS[name]())


if __name__ == "__main__":
    main()
