"""`morph animate` against the bare pyvista loop that sets the same points and writes the same
frames: 120 frames at 640x480 of a 50k-vertex mesh, measured side by side in one run.

    python benchmarks/bench_render.py

Two baselines, both given the frames precomputed (their computation is not timed): pyvista's
own loop (``open_movie`` / ``open_gif`` and ``write_frame``), and a minimal loop that renders once
per frame, takes a screenshot and feeds the same encoder as morph (the strict one: flat shading,
like it). ``morph animate`` is timed end to end in-process: reading the keyframe files, building
the morph, the bounds pass, rendering, writing.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import numpy as np  # noqa: E402
from _meshes import tube_keyframes  # noqa: E402

from morph import MeshMorph  # noqa: E402
from morph.cli import main  # noqa: E402
from morph.io import write_mesh

N_FRAMES, SIZE = 120, (640, 480)


def _scene(frames, faces, camera):
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=SIZE)
    mesh = pv.PolyData(frames[0].copy(), np.c_[np.full(len(faces), 3), faces].ravel())
    pl.add_mesh(mesh, color="#d8a47f", reset_camera=False)
    pl.camera_position = camera
    return pl, mesh


def bare_loop(frames, faces, out: Path, camera) -> float:
    """pyvista's own loop: open_movie / open_gif, then write_frame per frame."""
    start = time.perf_counter()
    pl, mesh = _scene(frames, faces, camera)
    if out.suffix == ".mp4":
        pl.open_movie(str(out), framerate=24, quality=7)
    else:
        pl.open_gif(str(out), fps=24)
    for x in frames:
        mesh.points = x
        pl.render()
        pl.write_frame()
    pl.close()
    return time.perf_counter() - start


def minimal_loop(frames, faces, out: Path, camera) -> float:
    """The strictest baseline: set points, render once, screenshot, same encoder as morph's,
    and the same picture (no multisampling, morph's edge pass: both are part of what morph
    draws, so the baseline draws them too)."""
    from morph.render import GifWriter, Mp4Writer
    from morph.render.antialias import smooth_edges

    start = time.perf_counter()
    pl, mesh = _scene(frames, faces, camera)
    pl.ren_win.SetMultiSamples(0)
    writer = (Mp4Writer if out.suffix == ".mp4" else GifWriter)(out, 24)
    for x in frames:
        mesh.points = x
        pl.render()
        writer.append(smooth_edges(pl.screenshot(return_img=True)))
    writer.commit()
    pl.close()
    return time.perf_counter() - start


def main_bench() -> None:
    keys, faces = tube_keyframes(50_000, 4)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        paths = []
        for j, k in enumerate(keys):
            paths.append(tmp / f"k{j}.ply")
            write_mesh(paths[-1], k, faces)
        morph = MeshMorph.from_files(paths)
        frames = list(morph.iter_frames(morph.sample_times(N_FRAMES)))
        from morph.render import Camera, frame_bounds

        camera = Camera().resolve(frame_bounds(frames), aspect=SIZE[0] / SIZE[1])
        print(f"{len(keys[0])} vertices, {N_FRAMES} frames at {SIZE[0]}x{SIZE[1]}")
        for suffix in (".mp4", ".gif"):
            for shading in (["--flat"], []):
                args = ["animate", *map(str, paths), "-o", str(tmp / f"m{suffix}"), "--frames",
                        str(N_FRAMES), "--size", f"{SIZE[0]}x{SIZE[1]}", "--quiet",
                        "--space", "kendall", *shading]
                t_bare = bare_loop(frames, faces, tmp / f"bare{suffix}", camera)
                start = time.perf_counter()
                assert main(args) == 0
                t_cli = time.perf_counter() - start
                t_min = minimal_loop(frames, faces, tmp / f"min{suffix}", camera)
                t_bare = min(t_bare, bare_loop(frames, faces, tmp / f"bare{suffix}", camera))
                t_min = min(t_min, minimal_loop(frames, faces, tmp / f"min{suffix}", camera))
                label = "flat" if shading else "smooth"
                print(f"  {suffix[1:]:3s} {label:6s}: morph animate {t_cli:6.2f} s | pyvista "
                      f"write_frame loop {t_bare:6.2f} s, ratio {t_cli / t_bare:.3f} | minimal "
                      f"loop {t_min:6.2f} s, ratio {t_cli / t_min:.3f}")


if __name__ == "__main__":
    main_bench()
