"""Real captured mesh animations for the benchmarks, cached outside the repository.

The sequences are public research data with shared connectivity, as collected in the
repository CraGL/Hyperspectral-Inverse-Skinning (``models/``): Vlasic et al. 2008 (crane walking,
samba), Briceño et al. 2003 (dance, jump), Sumner & Popović 2004 (horse and elephant gallops,
the collapsing horse) and the CMU chicken. Nothing of them is stored in this repository: ::

    git clone --depth 1 https://github.com/CraGL/Hyperspectral-Inverse-Skinning
    python benchmarks/captures.py Hyperspectral-Inverse-Skinning

converts each sequence into one ``.npz`` (vertices (T, N, 3), faces) in the cache folder
``$MORPH_CAPTURES`` (default ``~/.cache/morph/captures``). Benchmarks call :func:`load_capture`,
which returns None when a sequence is not cached, so that they skip it cleanly.

A clone that is a bare git directory (a mirror) works too: the files are then read with
``git show``.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

#: name -> (folder under models/, frames of one cycle when the capture repeats it, or None)
CAPTURES = {
    "crane": ("crane", None),
    "samba": ("samba", None),
    "dance": ("pdance", None),
    "jump": ("pjump", None),
    "horse-gallop": ("horse-gallop", 24),  # one cycle stored twice: frame i + 24 == frame i
    "elephant-gallop": ("elephant-gallop", 24),
    "chicken": ("chickenCrossing", None),
    "horse-collapse": ("horse-collapse", None),
}


def cache_folder() -> Path:
    return Path(os.environ.get("MORPH_CAPTURES", Path.home() / ".cache/morph/captures"))


def load_capture(name: str):
    """(vertices (T, N, 3), faces (M, 3), cycle) of a cached sequence, or None."""
    path = cache_folder() / f"{name}.npz"
    if not path.is_file():
        return None
    with np.load(path) as data:
        return data["vertices"], data["faces"], CAPTURES[name][1]


def _natural(name: str):
    return [int(s) if s.isdigit() else s for s in re.split(r"(\d+)", name)]


def _parse_obj(text: str):
    verts, faces = [], []
    for line in text.splitlines():
        if line.startswith("v "):
            verts.append(line.split()[1:4])
        elif line.startswith("f "):
            faces.append([int(c.split("/")[0]) - 1 for c in line.split()[1:4]])
    return np.asarray(verts, dtype=float), np.asarray(faces, dtype=np.int64)


def convert(source: Path) -> None:
    bare = (source / "HEAD").is_file() and not (source / "models").is_dir()
    out = cache_folder()
    out.mkdir(parents=True, exist_ok=True)
    for name, (folder, _) in CAPTURES.items():
        if bare:
            listing = subprocess.run(
                ["git", "--git-dir", str(source), "ls-tree", "--name-only", "HEAD",
                 f"models/{folder}/"], capture_output=True, text=True, check=True).stdout.split()
            files = sorted((f for f in listing if f.endswith(".obj")), key=_natural)
            texts = [subprocess.run(["git", "--git-dir", str(source), "show", f"HEAD:{f}"],
                                    capture_output=True, text=True, check=True).stdout
                     for f in files]
        else:
            files = sorted((source / "models" / folder).glob("*.obj"),
                           key=lambda p: _natural(p.name))
            texts = [f.read_text() for f in files]
        meshes = [_parse_obj(t) for t in texts]
        faces = meshes[0][1]
        if any(not np.array_equal(f, faces) for _, f in meshes):
            raise SystemExit(f"{name}: the frames do not share connectivity")
        vertices = np.stack([v for v, _ in meshes])
        tmp = out / f".{name}.tmp.npz"
        np.savez_compressed(tmp, vertices=vertices, faces=faces)
        os.replace(tmp, out / f"{name}.npz")
        print(f"{name}: {vertices.shape[0]} frames, {vertices.shape[1]} vertices, "
              f"{len(faces)} faces")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    convert(Path(sys.argv[1]))
