"""How much of the picture the subject fills: the steady camera against the following one
(issue 25), on the bundled sets, rendered by the command line as a user would.

    python benchmarks/bench_framing.py [--frames 48]

For every frame and panel: the bounding box of the pixels that differ from the background
(below the title's band), as a fraction of the panel's height and of its width; a panel's
fill is the larger of the two, and a frame's the larger over its panels (both panels share
one camera, so a blend that shrinks the subject is smaller than the morph beside it: that is
what the comparison shows). Reported: the mean and the smallest over all frames, the smallest
panel fill, and whether any frame touches a panel's border (clipped). Quality only: nothing
timed.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import imageio.v3 as iio  # noqa: E402
import numpy as np  # noqa: E402

from morph.cli import main  # noqa: E402
from morph.io.examples import example_landmarks  # noqa: E402
from morph.render.framing import TITLE_BAND  # noqa: E402

#: The bundled sets as the README renders them: (name, arguments, panels, size).
CASES = [
    ("tube", ["tube"], 1, (320, 240)),
    ("starfish vs linear", ["starfish", "--closed", "--compare", "linear", "--elevation", "35"],
     2, (480, 240)),
    ("limb deformation vs Kendall", ["limb", "--space", "deformation", "--compare", "kendall"],
     2, (480, 240)),
    ("fish vs linear", ["fish", "--links", "LINKS", "--closed", "--compare", "linear"], 2,
     (480, 240)),
]


def subject_fills(folder: Path, panels: int, titled: bool) -> tuple[np.ndarray, bool]:
    """Each frame's and panel's fill (the larger of the height and width fractions of the
    subject's box), and whether any frame reaches a panel's border."""
    fills, clipped = [], False
    for png in sorted(folder.glob("frame-*.png")):
        img = iio.imread(png)[..., :3].astype(int)
        h, w = img.shape[:2]
        subject = (np.abs(img - img[-1, -1]).sum(axis=-1) > 12)
        top = int(np.ceil(TITLE_BAND * h)) if titled else 0
        subject[:top] = False
        pw = w // panels
        for p in range(panels):
            part = subject[:, p * pw : (p + 1) * pw]
            rows, cols = np.flatnonzero(part.any(axis=1)), np.flatnonzero(part.any(axis=0))
            if not len(rows):
                fills.append(0.0)
                continue
            clipped |= bool(rows[-1] == h - 1 or cols[0] == 0 or cols[-1] == pw - 1
                            or (rows[0] == top and top == 0))
            fills.append(max((rows[-1] - rows[0] + 1) / h, (cols[-1] - cols[0] + 1) / pw))
    return np.array(fills), clipped


def run(frames: int) -> list[tuple]:
    links = str(example_landmarks("fish")[1])
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, args, panels, size in CASES:
            args = [links if a == "LINKS" else a for a in args]
            for camera in ("steady", "follow"):
                out = Path(tmp) / f"{name}-{camera}".replace(" ", "-")
                code = main(["animate", *args, "-o", str(out), "--frames", str(frames),
                             "--size", f"{size[0]}x{size[1]}", "--camera", camera, "--quiet",
                             "--space", "kendall"])
                assert code == 0, (name, camera)
                fills, clipped = subject_fills(out, panels, panels > 1)
                frame = fills.reshape(-1, panels).max(axis=1)
                rows.append((name, camera, frame.mean(), frame.min(), fills.min(), clipped))
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=48)
    ns = parser.parse_args()
    print("| set | camera | mean fill | smallest fill | smallest panel | clipped |")
    print("|---|---|---|---|---|---|")
    for name, camera, mean, least, panel, clipped in run(ns.frames):
        print(f"| {name} | {camera} | {mean:.0%} | {least:.0%} | {panel:.0%} | "
              f"{'yes' if clipped else 'no'} |")
    sys.exit(0)
