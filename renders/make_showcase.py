"""Make every picture the README shows, into ``renders/showcase/`` (see renders/README.md).

    python renders/make_showcase.py            # the README's pictures
    python renders/make_showcase.py --small -o /tmp/showcase   # tiny and quick (the test)

Each animation is a ``morph animate`` command line, run here through ``morph.cli.main`` exactly
as a user would type it (printed as it runs); the paper's figures come from ``morph figures``.
Files are written by morph's own atomic writers and moved into place only when made.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path

from morph.cli import main as morph

HERE = Path(__file__).resolve().parent

#: The README's animations: file name -> the ``morph animate`` arguments after the output.
#: Strain colours (edge-length change against the keyframes' own, blended in time) show what
#: the mesh comparisons are about: the blend squashes, the deformation space keeps lengths.
ANIMATIONS = {
    "demo.gif": ["starfish", "--closed", "--compare", "linear", "--color-by", "strain",
                 "--elevation", "35", "--frames", "48", "--size", "560x280", "--fps", "12",
                 "--colors", "48"],
    "limb.gif": ["limb", "--space", "deformation", "--compare", "kendall", "--color-by",
                 "strain", "--frames", "48", "--size", "560x280", "--fps", "12",
                 "--colors", "48"],
    # Landmarks: the two morphs are close, so the colours show where they differ.
    "fish.gif": ["fish", "--links", "FISH_LINKS", "--closed", "--compare", "linear",
                 "--color-by", "distance", "--frames", "40", "--size", "560x240", "--fps", "12",
                 "--colors", "32"],
}
#: ``--small``: the same commands at a tenth of the work.
SMALL = {"--frames": "6", "--size": "160x80"}
#: The paper's figures (``morph figures``).
FIGURES = ("r2.png", "sphere.png", "so3.gif", "shapes.png")


def commands(small: bool = False) -> dict[str, list[str]]:
    """Each animation's ``morph animate`` arguments (without ``-o``)."""
    from morph.io.examples import example_landmarks

    links = str(example_landmarks("fish")[1])
    out = {}
    for name, args in ANIMATIONS.items():
        args = [links if a == "FISH_LINKS" else a for a in args]
        if small:
            args = [SMALL.get(prev, a) for prev, a in zip(["", *args[:-1]], args, strict=True)]
        out[name] = args
    return out


def make(folder: Path, *, small: bool = False, figures: bool = True,
         force: bool = False) -> list[Path]:
    """Write the showcase into ``folder`` (created if needed); return the files written.

    Files of the showcase's names already there are replaced only in the repository's own
    ``renders/showcase`` (which this script made) or with ``force``: elsewhere they are
    somebody else's, and :class:`FileExistsError` says so before anything is written.
    """
    names = [*ANIMATIONS, *(FIGURES if figures else ())]
    present = [n for n in names if (folder / n).exists() or (folder / n).is_symlink()]
    own = folder.resolve() == (HERE / "showcase").resolve()
    if present and not (own or force):
        raise FileExistsError(f"{folder}: would replace {', '.join(present)}; choose a new or "
                              "empty folder, or pass --force")
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, args in commands(small).items():
        argv = ["animate", *args, "-o", str(folder / name), "--quiet"]
        print("morph " + " ".join(argv), flush=True)
        if morph(argv) != 0:
            raise SystemExit(f"failed: morph {' '.join(argv)}")
        written.append(folder / name)
    if figures:
        # `morph figures` writes a folder of its own: made beside, then moved in file by file.
        with tempfile.TemporaryDirectory(dir=folder) as tmp:
            print(f"morph figures -o {tmp}", flush=True)
            if morph(["figures", "-o", str(Path(tmp) / "figures")]) != 0:
                raise SystemExit("failed: morph figures")
            for name in FIGURES:
                os.replace(Path(tmp) / "figures" / name, folder / name)
                written.append(folder / name)
    return written


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=HERE / "showcase")
    parser.add_argument("--small", action="store_true", help="tiny pictures, few frames")
    parser.add_argument("--no-figures", action="store_true", help="only the animations")
    parser.add_argument("--force", action="store_true",
                        help="replace files of the showcase's names in another folder")
    ns = parser.parse_args()
    try:
        written = make(ns.output, small=ns.small, figures=not ns.no_figures, force=ns.force)
    except FileExistsError as exc:
        print(f"make_showcase: error: {exc}", file=sys.stderr)
        sys.exit(2)
    for path in written:
        print(f"{path}  {path.stat().st_size / 1e3:.0f} kB")
    shutil.rmtree(ns.output / "__pycache__", ignore_errors=True)
    sys.exit(0)
