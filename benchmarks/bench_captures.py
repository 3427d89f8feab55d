"""Held-out frames of real captured motion (issue 23): every method, the default, several
keyframe spacings.

    python benchmarks/captures.py CLONE      # once: cache the sequences (see captures.py)
    python benchmarks/bench_captures.py [NAME ...] [--spacings 4,8,16] [--frames 97]

For each cached sequence and spacing s, the keyframes are frames 0, s, 2s, ... of the first
``--frames`` frames (gallops: one cycle, closed) at their own frame times, and every frame in
between is held out and predicted at its time. Errors, as percentages of the bounding-box
diagonal of the true frames: raw RMS over vertices, RMS after the best similarity (Procrustes
of the prediction onto the truth), and the mean relative edge-length error |l / l_true - 1|.
Sequences that are not cached are skipped with a note. "best" is the best of the four
methods as they were (tension 0) by raw RMS; "default / best" the default's raw RMS over it.
Quality only: nothing is timed here (bench_build.py times the builds).
"""

from __future__ import annotations

import argparse

import numpy as np
from captures import CAPTURES, load_capture

from morph import MeshMorph, VertexBlend
from morph.geometry import unique_edges


def similarity_rms(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """RMS of x_f - y_f after the best similarity of x_f onto y_f, per frame; (F, N, 3)."""
    xc = x - x.mean(axis=1, keepdims=True)
    yc = y - y.mean(axis=1, keepdims=True)
    u, s, vt = np.linalg.svd(np.swapaxes(xc, 1, 2) @ yc)
    d = np.sign(np.linalg.det(u @ vt))
    s[:, -1] *= d
    scale = s.sum(axis=1) / (xc**2).sum(axis=(1, 2))
    u[:, :, -1] *= d[:, None]
    fitted = scale[:, None, None] * (xc @ (u @ vt))
    return np.sqrt(((fitted - yc) ** 2).sum(-1).mean(axis=1))


def errors(pred: np.ndarray, truth: np.ndarray, edges: np.ndarray) -> tuple[float, float, float]:
    diag = np.linalg.norm(truth.max(axis=(0, 1)) - truth.min(axis=(0, 1)))
    raw = np.sqrt(((pred - truth) ** 2).sum(-1).mean())
    sim = np.sqrt((similarity_rms(pred, truth) ** 2).mean())

    def lengths(x):
        return np.linalg.norm(x[:, edges[:, 0]] - x[:, edges[:, 1]], axis=-1)

    edge = np.abs(lengths(pred) / np.maximum(lengths(truth), 1e-300) - 1)
    return 100 * raw / diag, 100 * sim / diag, 100 * float(np.median(edge.mean(axis=0)))


#: name -> builder(keyframes, faces, times, closed)
METHODS = {
    "linear": lambda k, f, t, c: VertexBlend(k, f, times=t, closed=c, method="linear"),
    "vertex spline": lambda k, f, t, c: VertexBlend(k, f, times=t, closed=c,
                                                    method="vertex-spline"),
    "Kendall": lambda k, f, t, c: MeshMorph(k, f, times=t, closed=c, space="kendall",
                                            tension=0),
    "deformation": lambda k, f, t, c: MeshMorph(k, f, times=t, closed=c, space="deformation",
                                                tension=0),
    "Kendall auto": lambda k, f, t, c: MeshMorph(k, f, times=t, closed=c, space="kendall",
                                                 tension="auto"),
    "deformation auto": lambda k, f, t, c: MeshMorph(k, f, times=t, closed=c,
                                                     space="deformation", tension="auto"),
    "default": lambda k, f, t, c: MeshMorph(k, f, times=t, closed=c),
}
#: The four methods the default is measured against (tension 0: the methods as they were).
BASELINES = ("linear", "vertex spline", "Kendall", "deformation")


def configurations(name: str, n_frames: int, spacings):
    data = load_capture(name)
    if data is None:
        return
    vertices, faces, cycle = data
    closed = cycle is not None
    frames = vertices[:cycle] if closed else vertices[:n_frames]
    for s in spacings:
        count = len(frames)
        if closed and count % s:
            continue
        last = count if closed else (count - 1) // s * s + 1
        keys = np.arange(0, last if not closed else count, s)
        times = np.r_[keys, count] if closed else keys
        held = np.setdiff1d(np.arange(last if not closed else count), keys)
        if len(keys) < 3 or len(held) == 0:
            continue
        yield s, frames[keys], faces, times.astype(float), closed, held.astype(float), \
            frames[held]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*", default=list(CAPTURES))
    ap.add_argument("--spacings", default="4,8,16")
    ap.add_argument("--frames", type=int, default=97)
    ap.add_argument("--methods", default=",".join(METHODS))
    args = ap.parse_args()
    spacings = [int(s) for s in args.spacings.split(",")]
    methods = args.methods.split(",")
    print("| sequence | s | K | " + " | ".join(methods) + " | best | default / best |")
    print("|---|---|---|" + "---|" * (len(methods) + 2))
    for name in args.names:
        if load_capture(name) is None:
            print(f"| {name} | not cached: skipped |")
            continue
        gallop_spacings = [3, 4, 6, 8] if CAPTURES[name][1] else spacings
        for s, keys, faces, times, closed, ts, truth in configurations(
                name, args.frames, gallop_spacings):
            e = unique_edges(faces)
            cells = []
            results, chosen = {}, ""
            for m in methods:
                morph = METHODS[m](list(keys), faces, times, closed)
                results[m] = errors(morph.frames(ts), truth, e)
                if m == "default":
                    chosen = morph.space
            base = [m for m in BASELINES if m in results]
            best = min(base, key=lambda m: results[m][0]) if base else ""
            for m in methods:
                raw, sim, edge = results[m]
                cells.append(f"{raw:.2f} / {sim:.2f} / {edge:.2f}"
                             + (f" ({chosen})" if m == "default" else ""))
            ratio = (f"{results['default'][0] / results[best][0]:.3f}"
                     if best and "default" in results else "")
            print(f"| {name} | {s} | {len(keys)} | " + " | ".join(cells)
                  + f" | {best} | {ratio} |", flush=True)


if __name__ == "__main__":
    main()
