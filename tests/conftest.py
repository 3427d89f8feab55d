"""Fixtures: generated keyframe sets, the bundled example meshes, and the shared pose sets."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]
POSES = Path(os.environ.get("MORPH_POSES", ROOT.parent / "shared" / "data" / "poses"))
POSE_SETS = ["cylinder", "cube", "cheburashka", "wolf", "cow"]
BUNDLED_SETS = ["tube", "starfish"]


def small_tube(n_around: int = 12, n_along: int = 14):
    """A capped tube along z (n_around * n_along + 2 vertices) and its faces."""
    phi = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    z = np.linspace(0, 2.0, n_along)
    v = np.concatenate([np.c_[0.3 * np.cos(phi), 0.3 * np.sin(phi), np.full(n_around, zi)]
                        for zi in z])
    v = np.vstack([v, [0, 0, 0], [0, 0, 2.0]])
    faces = []
    for i in range(n_along - 1):
        for j in range(n_around):
            a, b = i * n_around + j, i * n_around + (j + 1) % n_around
            faces += [[a, b, b + n_around], [a, b + n_around, a + n_around]]
    last = (n_along - 1) * n_around
    for j in range(n_around):
        faces += [[len(v) - 2, (j + 1) % n_around, j], [len(v) - 1, last + j,
                                                        last + (j + 1) % n_around]]
    return v, np.array(faces)


def write_keyframes(folder: Path, n: int = 3, name: str = "key") -> list[Path]:
    """``n`` PLY keyframes of a small bending tube (``name-0.ply``, ...) in ``folder``."""
    import trimesh

    v, f = small_tube(6, 5)
    paths = []
    for j in range(n):
        p = folder / f"{name}-{j}.ply"
        trimesh.Trimesh(bend(v, 0.6 * j, 0.3 * j), f, process=False).export(p)
        paths.append(p)
    return paths


def bend(v: np.ndarray, angle: float, twist: float = 0.0, bulge: float = 0.0) -> np.ndarray:
    """Bend a tube along z into an arc of the given total angle, twist it and bulge it."""
    z = v[:, 2] / 2.0
    r = Rotation.from_rotvec(np.c_[np.zeros_like(z), angle * z, twist * z])
    local = np.c_[v[:, :2] * (1 + bulge * np.sin(np.pi * z))[:, None], np.zeros_like(z)]
    if abs(angle) < 1e-12:
        spine = np.c_[np.zeros_like(z), np.zeros_like(z), 2.0 * z]
    else:
        rad = 2.0 / angle
        spine = np.c_[rad * (1 - np.cos(angle * z)), np.zeros_like(z), rad * np.sin(angle * z)]
    return spine + r.apply(local)


@pytest.fixture(scope="session")
def generated():
    """Four keyframes of a small tube: bend, twist, bulge; the last also moves and turns."""
    v, f = small_tube()
    keys = [bend(v, 0.0), bend(v, 1.2, 0.5, 0.2), bend(v, -0.8, 1.5, -0.1),
            bend(v, 0.5, -0.7, 0.3)]
    rot = Rotation.from_rotvec([0.4, 2.0, -0.6])  # 2.1 rad: more than 90 degrees
    keys[3] = rot.apply(keys[3]) * 1.4 + [3.0, -1.0, 2.0]
    keys[2] = Rotation.from_rotvec([0, 0, 1.8]).apply(keys[2]) + [1.0, 0.0, 0.0]
    return keys, f


def bundled_paths(name: str) -> list[Path]:
    return sorted((ROOT / "meshes" / name).glob(f"{name}-*.ply"))


def pose_paths(name: str) -> list[Path]:
    """Paths of a shared pose set; skips the test when the folder is absent."""
    folder = POSES / name
    paths = sorted(folder.glob("*.obj"))
    if not paths:
        pytest.skip(f"shared pose set {name!r} not found at {folder}")
    return paths


def bend_at_joint(v: np.ndarray, angle: float, joint: float = 1.0, width: float = 1.2):
    """Bend a tube along z at a joint: above z = joint it turns about the y axis by ``angle``,
    the turn spread smoothly over a band of ``width`` (an elbow, not a uniform arc)."""
    z = v[:, 2]
    s = np.clip((z - (joint - width / 2)) / width, 0, 1)
    s = s * s * (3 - 2 * s)  # smoothstep
    # each slice turns by angle * s about the axis through (0, 0, z_s) of the band's start
    out = v.copy()
    base = joint - width / 2
    theta = angle * s
    # arc through the band, then straight: integrate the direction along z
    zs = np.linspace(0, 2, 2001)
    ss = np.clip((zs - base) / width, 0, 1)
    th = angle * ss * ss * (3 - 2 * ss)
    spine_x = np.concatenate([[0], np.cumsum(np.sin(th[1:]) * np.diff(zs))])
    spine_z = np.concatenate([[0], np.cumsum(np.cos(th[1:]) * np.diff(zs))])
    cx, cz = np.interp(z, zs, spine_x), np.interp(z, zs, spine_z)
    out[:, 0] = cx + v[:, 0] * np.cos(theta)
    out[:, 2] = cz - v[:, 0] * np.sin(theta)
    return out


def default_sigint():
    """preexec_fn: give a child the terminal's SIGINT (a test runner started in the background
    has SIGINT ignored, and Python then keeps it ignored)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def interrupt_when_ready(proc, ready, sig, code) -> str:
    """Wait (up to a minute) until ``ready()``, send ``sig`` to ``proc``, check that it exits
    with ``code`` and one line saying no output was written; return its stderr."""
    import time

    deadline = time.monotonic() + 60
    while not ready() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert len(err.strip().splitlines()) == 1 and "no output written" in err
    return err
