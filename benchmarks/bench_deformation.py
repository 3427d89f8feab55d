"""The deformation space (issue 10): quality on an articulated limb, speed at 100k vertices.

    python benchmarks/bench_deformation.py

1. The generated limb (``meshes/limb``, 5 keyframes at phases 0, 0.25, ..., 1) against its true
   in-betweens at 36 held-out phases (``meshes/generate.py: limb_pose``): position error (RMS
   over vertices, relative to the limb's RMS radius) and mean |edge / true edge - 1|, for the
   linear blend, the per-vertex cubic spline, the Kendall morph and the deformation space.
2. ``frames(ts)`` for N ≈ 100,000 vertices, 300 frames, against the bare multi-right-hand-side
   back-substitution of the same frames with the same factorisation (the method's floor).
3. Building the morph against N; peak memory of ``iter_frames``.
"""

from __future__ import annotations

import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
from _meshes import tube_keyframes
from _timing import best_time

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "meshes"))
import generate  # noqa: E402

from morph import MeshMorph, VertexBlend, example_keyframes, load_keyframes  # noqa: E402


def edges(faces):
    e = np.r_[faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]
    return np.unique(np.sort(e, axis=1), axis=0)


def limb_quality() -> None:
    keys, faces = load_keyframes(example_keyframes("limb"))
    v0, f0 = generate.limb_pose(0.0)
    taus = np.linspace(0, 1, 41)
    held = ~np.isclose(taus * 4, np.round(taus * 4))
    truth = np.stack([generate.limb_pose(t, v0, f0)[0] @ generate.Y_UP for t in taus[held]])
    ts = taus[held] * 4
    e = edges(faces)

    def lengths(x):
        return np.linalg.norm(x[..., e[:, 0], :] - x[..., e[:, 1], :], axis=-1)

    size = np.sqrt(((truth - truth.mean(axis=1, keepdims=True)) ** 2).sum(-1).mean())
    print(f"limb: {len(keys)} keyframes, {len(keys[0])} vertices, {held.sum()} held-out phases")
    print("| morph | position RMS / size | mean abs(edge/true - 1) | ms per frame |")
    print("|---|---|---|---|")
    for name, m in [("linear blend", VertexBlend(keys, faces, method="linear")),
                    ("vertex spline", VertexBlend(keys, faces, method="vertex-spline")),
                    ("Kendall (optimal)", MeshMorph(keys, faces, space="kendall")),
                    ("deformation (optimal)", MeshMorph(keys, faces, space="deformation"))]:
        t = best_time(lambda m=m: m.frames(ts), repeat=3)
        x = m.frames(ts)
        pos = np.sqrt(((x - truth) ** 2).sum(-1).mean()) / size
        edge = np.abs(lengths(x) / lengths(truth) - 1).mean()
        print(f"| {name} | {pos:.4f} | {edge:.4f} | {1000 * t / len(ts):.2f} |")


def speed_at_100k() -> None:
    keys, faces = tube_keyframes(100_000, 6)
    start = time.perf_counter()
    m = MeshMorph(keys, faces, space="deformation")
    t_build = time.perf_counter() - start
    ts = m.sample_times(300)
    field = m.deformation
    rhs = np.random.default_rng(0).normal(size=(len(field.free), 3 * len(ts)))
    t_solve = best_time(lambda: field.solver.solve(rhs), repeat=2)
    t_frames = best_time(lambda: m.frames(ts), repeat=2)
    print(f"\nN = {m.n_vertices} vertices, {len(faces)} faces, K = 6, 300 frames:")
    print(f"build {t_build:.2f} s; frames {t_frames:.2f} s; bare back-substitution "
          f"(900 right-hand sides) {t_solve:.2f} s; ratio {t_frames / t_solve:.2f}")
    tracemalloc.start()
    for _ in m.iter_frames(ts[:32], chunk=8):
        pass
    small = tracemalloc.get_traced_memory()[1]
    tracemalloc.reset_peak()
    for _ in m.iter_frames(ts, chunk=8):
        pass
    large = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(f"iter_frames peak memory: {small / 2**20:.0f} MB for 32 frames, "
          f"{large / 2**20:.0f} MB for 300")


def build_vs_n() -> None:
    print("\n| N | build (K = 6) | per vertex |")
    print("|---|---|---|")
    for n in (25_000, 50_000, 100_000):
        keys, faces = tube_keyframes(n, 6)
        start = time.perf_counter()
        m = MeshMorph(keys, faces, space="deformation")
        t = time.perf_counter() - start
        print(f"| {m.n_vertices} | {t:.2f} s | {1e6 * t / m.n_vertices:.1f} µs |")


if __name__ == "__main__":
    limb_quality()
    speed_at_100k()
    build_vs_n()
