"""Export (issue 12): file sizes and times of one morph written every way morph can write it.

    python benchmarks/bench_export.py

For the bundled tube (3,074 vertices) and, when ``../shared/data/poses`` is present, the cow
(11,666 vertices): 120 frames at 24 fps as a glTF morph-target animation (auto targets: exact
span targets for the Kendall morph; compressed for the deformation space; one target per frame),
a USD point cache (binary), a PLY and an OBJ sequence, and a 640x480 MP4. Times are end to end
(morph built once beforehand), the glTF's achieved error is reported.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from morph import MeshMorph, example_keyframes, export_morph
from morph.export import export_animation
from morph.render import RenderStyle, render_morph

N_FRAMES = 120
POSES = Path(__file__).resolve().parents[2] / "shared" / "data" / "poses"


def _size(path: Path) -> int:
    if path.is_dir():
        return sum(p.stat().st_size for p in path.iterdir() if p.is_file())
    return path.stat().st_size


def run(name: str, paths: list[Path]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for space in ("kendall", "deformation"):
            m = MeshMorph.from_files(paths, space=space)
            ts = m.sample_times(N_FRAMES)
            m.frames(ts)  # warm
            print(f"{name}, {m.n_vertices} vertices, {len(paths)} keyframes, {space} space, "
                  f"{N_FRAMES} frames:")
            rows = []
            for label, out, kw in (("glb (auto)", "a.glb", {}),
                                   ("glb (frames)", "f.glb", {"targets": "frames"}),
                                   ("usdc", "a.usdc", {})):
                start = time.perf_counter()
                info = export_animation(m, tmp / out, ts=ts, **kw)
                took = time.perf_counter() - start
                note = ""
                if info.targets is not None:
                    mt = info.targets
                    n_pos = int((abs(mt.targets).reshape(len(mt.targets), -1).max(axis=1)
                                 > 0).sum())
                    note = (f"{mt.kind}: {n_pos} position + {len(mt.targets) - n_pos} "
                            f"normal-only targets, error {mt.error:.1e} "
                            f"(tolerance {mt.tolerance:.1e})")
                rows.append((label, _size(info.path), took, note))
            for fmt in ("ply", "obj"):
                start = time.perf_counter()
                export_morph(m, tmp / fmt, ts=ts, fmt=fmt)
                rows.append((f"{fmt} sequence", _size(tmp / fmt), time.perf_counter() - start,
                             ""))
            if space == "kendall":
                start = time.perf_counter()
                render_morph(m, tmp / "a.mp4", n_frames=N_FRAMES, quiet=True,
                             style=RenderStyle(size=(640, 480)))
                rows.append(("mp4 640x480", _size(tmp / "a.mp4"), time.perf_counter() - start,
                             "pictures only"))
            for label, size, took, note in rows:
                print(f"  {label:14s} {size / 1e6:8.2f} MB  {took:6.2f} s  {note}")


def main() -> None:
    run("tube", example_keyframes("tube"))
    cow = sorted((POSES / "cow").glob("*.obj"))
    if cow:
        run("cow", cow)
    else:
        print(f"(the cow is skipped: {POSES} not found)", file=sys.stderr)


if __name__ == "__main__":
    main()
