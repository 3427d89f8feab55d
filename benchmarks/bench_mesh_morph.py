"""MeshMorph speed and memory, each figure measured side by side in one run.

    python benchmarks/bench_mesh_morph.py

1. ``frames`` for N = 100,000 vertices, K = 6 keyframes, F = 300 frames, against the plain numpy
   linear blend of the same keyframes into the same frames (one matrix product), and against the
   reference implementation that runs de Casteljau on full vertex arrays.
2. Building the morph (K = 10) at N = 25k, 50k, 100k, 200k.
3. Peak memory of lazily produced frames (``iter_frames``), 30 and 3,000 frames of N = 100,000.
"""

from __future__ import annotations

import time
import tracemalloc

import numpy as np
from _meshes import tube_keyframes
from _timing import best_time

from morph import MeshMorph, VertexBlend


def frames_vs_linear_and_reference() -> None:
    keys, faces = tube_keyframes(100_000, 6)
    m = MeshMorph(keys, faces, space="kendall")
    n = m.n_vertices
    ts = m.sample_times(300)
    lin = VertexBlend(keys, faces, method="linear")
    weights = lin.blend_curve(ts)  # (300, 6) hat-function weights
    flat = np.stack(keys).reshape(6, -1)
    m.frames(ts[:2])
    t_fast = best_time(lambda: m.frames(ts), repeat=5)
    t_blend = best_time(lambda: weights @ flat, repeat=5)
    start = time.perf_counter()
    ref = m.reference_frames(ts)
    t_ref = time.perf_counter() - start
    err = np.abs(ref - m.frames(ts)).max() / np.abs(ref).max()
    print(f"N = {n}, K = 6, F = 300 (float64 output, {300 * n * 3 * 8 / 1e6:.0f} MB)")
    print(f"  MeshMorph.frames            {t_fast:8.3f} s")
    print(f"  numpy linear blend (GEMM)   {t_blend:8.3f} s   ratio frames / blend = "
          f"{t_fast / t_blend:.2f}")
    print(f"  reference (full arrays)     {t_ref:8.3f} s   ratio reference / frames = "
          f"{t_ref / t_fast:.1f}   (max relative difference {err:.1e})")


def build_scaling() -> None:
    print("Building the morph, K = 10 (weights, alignment, Gram, curves):")
    base = None
    for n in (25_000, 50_000, 100_000, 200_000):
        keys, faces = tube_keyframes(n, 10)
        t = best_time(lambda k=keys, f=faces: MeshMorph(k, f, space="kendall"), repeat=3)
        base = base or t / len(keys[0])
        print(f"  N = {len(keys[0]):7d}: {t:7.3f} s  ({t / len(keys[0]) * 1e6:.2f} us / vertex, "
              f"{t / len(keys[0]) / base:.2f}x the per-vertex cost at 25k)")


def lazy_memory() -> None:
    keys, faces = tube_keyframes(100_000, 6)
    m = MeshMorph(keys, faces, space="kendall")
    m.frames(m.sample_times(2))  # kernels loaded before measuring
    print("Peak memory of iter_frames (chunk 16), N = 100,000, beyond the morph itself:")
    for f in (30, 3000):
        tracemalloc.start()
        checksum = 0.0
        for frame in m.iter_frames(m.sample_times(f)):
            checksum += float(frame[0, 0])
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        print(f"  {f:5d} frames: peak {peak / 1e6:7.1f} MB "
              f"(all frames at once would be {f * m.n_vertices * 3 * 8 / 1e6:8.1f} MB)")


if __name__ == "__main__":
    frames_vs_linear_and_reference()
    build_scaling()
    lazy_memory()
