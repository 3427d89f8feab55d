"""Scale (issue 11), each figure measured side by side in one run.

    python benchmarks/bench_scale.py            # everything (~10 minutes on 2 cores)
    python benchmarks/bench_scale.py build frames single render memory

1. ``build``: building a morph against the number of keyframes K (10 ... 1000, a ~500-vertex
   tube), and against N (K = 6); the cost of a frame at K = 10 and K = 400.
2. ``frames``: ``frames`` (F = 300, K = 6) against the linear blend's GEMM of the same frames,
   at N = 1k, 10k, 100k.
3. ``single``: ``frame(t)`` one at a time against the per-frame cost of a batch, N = 100k.
4. ``render``: ``morph animate`` in one process against a bare pyvista loop doing the same
   frames; ``--jobs 1`` against ``--jobs 2``; the encoder's share of a run.
5. ``memory``: peak memory of ``morph animate`` for 1,000 and 10,000 frames.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _meshes import tube_keyframes
from _timing import best_time
from bench_render import SIZE, minimal_loop

from morph import MeshMorph, VertexBlend, example_keyframes
from morph.render import RenderStyle, open_writer, render_morph
from morph.render.parallel import available_cores


def build() -> None:
    print("Build time against K (tube of ~500 vertices, random poses):")
    times = {}
    for k in (10, 50, 100, 400, 1000):
        keys, faces = tube_keyframes(500, k, seed=1)
        start = time.perf_counter()
        m = MeshMorph(keys, faces, space="kendall")
        times[k] = time.perf_counter() - start
        ts = m.sample_times(300)
        m.frames(ts)
        per_frame = best_time(lambda m=m, ts=ts: m.frames(ts), repeat=5) / 300
        times[f"frame{k}"] = per_frame
        print(f"  K = {k:5d}: build {times[k]:7.2f} s   frames: {per_frame * 1e6:6.1f} us each")
    print(f"  K = 400 / K = 100 build: {times[400] / times[100]:.2f} (target <= 6); "
          f"K = 400 in {times[400]:.1f} s (target <= 10 s)")
    print(f"  per frame, K = 400 / K = 10: {times['frame400'] / times['frame10']:.2f} "
          "(target <= 2)")
    print("Build time against N (K = 6):")
    for n in (10_000, 100_000):
        keys, faces = tube_keyframes(n, 6)
        t = best_time(lambda k=keys, f=faces: MeshMorph(k, f, space="kendall"), repeat=2)
        print(f"  N = {len(keys[0]):7d}: {t:6.2f} s ({t / len(keys[0]) * 1e6:.1f} us / vertex)")


def frames() -> None:
    print("frames (F = 300, K = 6) against the linear blend's GEMM:")
    for n in (1_000, 10_000, 100_000):
        keys, faces = tube_keyframes(n, 6)
        m = MeshMorph(keys, faces, space="kendall")
        ts = m.sample_times(300)
        weights = VertexBlend(keys, faces, method="linear").blend_curve(ts)
        flat = np.stack(keys).reshape(6, -1)
        m.frames(ts)  # the expanded segment bases, built once
        t_m = best_time(lambda m=m, ts=ts: m.frames(ts), repeat=7)
        t_b = best_time(lambda w=weights, x=flat: w @ x, repeat=7)
        print(f"  N = {len(keys[0]):7d}: frames {t_m * 1e3:7.1f} ms   GEMM {t_b * 1e3:7.1f} ms"
              f"   ratio {t_m / t_b:.2f} (target <= 3 at 10k and 100k)")


def single() -> None:
    keys, faces = tube_keyframes(100_000, 6)
    m = MeshMorph(keys, faces, space="kendall")
    n = m.n_vertices
    ts = m.sample_times(300)
    m.frames(ts)
    m.frame(ts[0])
    batch = best_time(lambda: m.frames(ts), repeat=5) / 300
    some = ts[::10]
    kept = best_time(lambda: [m.frame(t) for t in some], repeat=5) / len(some)
    # A viewer shows a frame and drops it: its memory is reused for the next one.
    dropped = best_time(lambda: [m.frame(t)[0, 0] for t in some], repeat=5) / len(some)
    # The same allocations with no morph at all: a fresh 2.4 MB array per frame (4 KiB pages,
    # faulted in as they are written) against one 720 MB batch (numpy asks for huge pages).
    ones_kept = best_time(lambda: [np.ones((1, n, 3)) for _ in some], repeat=5) / len(some)
    ones_batch = best_time(lambda: np.ones((300, n, 3)), repeat=5) / 300
    print(f"frame(t) at N = {n}, against {batch * 1e3:.2f} ms per frame in a batch of 300:")
    print(f"  frames dropped after use: {dropped * 1e3:.2f} ms each, ratio {dropped / batch:.2f} "
          "(target <= 3)")
    print(f"  frames kept in a list:    {kept * 1e3:.2f} ms each, ratio {kept / batch:.2f}; "
          f"np.ones of a frame kept: {ones_kept * 1e3:.2f} ms, {ones_kept / ones_batch:.2f}x "
          "its share of one np.ones batch")


def render() -> None:
    m = MeshMorph.from_files(example_keyframes("tube"))
    size, n = SIZE, 96
    style = RenderStyle(size=size, smooth=False)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "a.mp4"

        def ours(jobs=1, kind="mp4"):
            render_morph(m, out.with_suffix("." + kind), n_frames=n, style=style, quiet=True,
                         force=True, jobs=jobs)

        # The baseline: bench_render's minimal loop (same frames precomputed, same camera,
        # render, screenshot, the same encoder).
        frames = m.frames(m.sample_times(n))
        camera = render_morph(m, out, n_frames=4, style=style, quiet=True, force=True).cameras[0]
        minimal_loop(frames[:4], m.faces, out, camera)  # warm up: libraries, shaders
        # Interleaved rounds, best of each: the shared machine's drift hits both alike.
        bare, one = [], []
        for _ in range(7):
            bare.append(minimal_loop(frames, m.faces, out, camera))
            one.append(best_time(ours, repeat=1))
        t_bare, t_one = min(bare), min(one)
        paired = float(np.median(np.array(one) / np.array(bare)))
        t_two = best_time(lambda: ours(2), repeat=3)
        print(f"morph animate, {n} frames of {size[0]}x{size[1]} (tube, 3,074 vertices, flat):")
        print(f"  bare pyvista loop       {t_bare:6.2f} s")
        print(f"  render_morph, 1 process {t_one:6.2f} s   ratio to bare {t_one / t_bare:.2f} "
              "(target <= 1.1)")
        print(f"  median of the 7 paired rounds' ratios {paired:.2f}")
        print(f"  render_morph, --jobs 2  {t_two:6.2f} s   speed-up {t_one / t_two:.2f} on "
              f"{available_cores()} cores")
        # One llvmpipe thread (what each of 16 workers on 16 cores would have), in a fresh
        # process: Mesa reads LP_NUM_THREADS when it creates the GL context.
        code = ("import time; from morph import MeshMorph, example_keyframes; "
                "from morph.render import RenderStyle, render_morph; "
                "m = MeshMorph.from_files(example_keyframes('tube')); s = RenderStyle("
                f"size={size}, smooth=False); render_morph(m, {str(out)!r}, n_frames=4, "
                "style=s, quiet=True, force=True); t = time.perf_counter(); "
                f"render_morph(m, {str(out)!r}, n_frames={n}, style=s, quiet=True, force=True);"
                " print(time.perf_counter() - t)")
        for threads in (1, 2):
            env = {**os.environ, "LP_NUM_THREADS": str(threads)}
            took = float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                        capture_output=True, text=True).stdout.split()[-1])
            print(f"  one process, LP_NUM_THREADS={threads}: {took / n * 1e3:5.1f} ms a frame")
        # The encoder's share: the same frames' images written without rendering.
        img = np.zeros((size[1], size[0], 3), np.uint8)
        img[100:300, 200:400] = (216, 164, 127)
        for kind in ("mp4", "gif"):
            def encode(kind=kind):
                w = open_writer(out.with_suffix("." + kind), 24.0, force=True)
                for i in range(n):
                    img[i % 100] = i
                    w.append(img)
                w.commit()
            t_enc = best_time(encode, repeat=3)
            t_run = best_time(lambda kind=kind: ours(1, kind), repeat=2)
            print(f"  {kind}: encoding alone {t_enc / n * 1e3:5.1f} ms a frame, a whole run "
                  f"{t_run / n * 1e3:5.1f} ms a frame (encoder share {t_enc / t_run:.0%})")


def memory() -> None:
    keys = [str(p) for p in example_keyframes("tube")]
    with tempfile.TemporaryDirectory() as tmp:
        for n in (1_000, 10_000):
            out = Path(tmp) / f"a{n}.mp4"
            # VmHWM: this process's peak resident memory (ru_maxrss would include the
            # benchmark's own peak, which Linux carries across exec).
            code = ("import re, sys; from morph.cli import main; rc = main(sys.argv[1:]); "
                    "s = open('/proc/self/status').read(); "
                    "print(re.search(r'VmHWM:\\s+(\\d+)', s).group(1)); sys.exit(rc)")
            start = time.perf_counter()
            res = subprocess.run([sys.executable, "-c", code, "animate", *keys, "-o", str(out),
                                  "--frames", str(n), "--size", "64x48", "--quiet",
                                  "--space", "kendall"],
                                 capture_output=True, text=True, check=True)
            took = time.perf_counter() - start
            peak = int(res.stdout.strip().splitlines()[-1]) / 1024
            print(f"morph animate, {n:6d} frames (64x48 MP4): peak memory {peak:6.0f} MB, "
                  f"{took:5.1f} s")


if __name__ == "__main__":
    parts = sys.argv[1:] or ["build", "frames", "single", "render", "memory"]
    for part in parts:
        globals()[part]()
        sys.stdout.flush()
