"""Building a morph against the number of keyframes (issue 23): deformation beside Kendall.

    python benchmarks/bench_build.py [--repeat 3] [--tension 0|auto]

Keyframes every 4th frame of the crane walking capture (10,002 vertices; see captures.py), or
of the generated tube with 10,000 vertices when the capture is not cached: K = 7, 13, 25, 49
(the capture has 175 frames: K = 44 at most there). Both morphs are built alternately in the
same process on the same keyframes, ``--repeat`` pairs (so that the machine's drift hits both
alike): the best time of each, and the median of the pairs' ratios; one process, the default
BLAS threads.
"""

from __future__ import annotations

import argparse
import statistics
import time

from _meshes import tube_keyframes
from captures import load_capture

from morph import MeshMorph


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--tension", default="0", help="both morphs' tension: a number or auto")
    args = ap.parse_args()
    tension = args.tension if args.tension == "auto" else float(args.tension)
    data = load_capture("crane")
    if data is None:
        print("crane not cached: the generated tube instead")
        keys, faces = tube_keyframes(10_000, 49)
        source = "tube"
    else:
        vertices, faces, _ = data
        keys, source = list(vertices[::4]), "crane, every 4th frame"
    print(f"{source}: {len(keys[0])} vertices, {len(faces)} faces, tension {args.tension}")
    print("| K | Kendall build s | deformation build s | ratio of bests | median ratio of "
          "pairs | deformation s per keyframe |")
    print("|---|---|---|---|---|---|")
    for k in (7, 13, 25, 49):
        if k > len(keys):
            continue
        part = keys[:k]
        MeshMorph(part, faces, space="deformation")  # warm: imports, first allocations
        pairs = []
        for _ in range(args.repeat):
            start = time.perf_counter()
            MeshMorph(part, faces, space="kendall", tension=tension)
            mid = time.perf_counter()
            MeshMorph(part, faces, space="deformation", tension=tension)
            pairs.append((mid - start, time.perf_counter() - mid))
        kendall, deform = min(p[0] for p in pairs), min(p[1] for p in pairs)
        ratio = statistics.median(d / k_ for k_, d in pairs)
        print(f"| {k} | {kendall:.2f} | {deform:.2f} | {deform / kendall:.2f} | {ratio:.2f} | "
              f"{deform / k:.3f} |", flush=True)

if __name__ == "__main__":
    main()
