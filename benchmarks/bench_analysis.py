"""Shape analysis on the real pose sets: distance matrix, Fréchet mean, tangent PCA.

    python benchmarks/bench_analysis.py [POSES_FOLDER]

Reads ../shared/data/poses by default (skips sets that are absent).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from morph import distance_matrix, frechet_mean, load_keyframes, tangent_pca
from morph.geometry import vertex_weights

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent / "shared" / "data" / "poses"
    print(f"{'set':12s} {'shapes':>6s} {'vertices':>8s} {'distances':>10s} {'mean':>8s} "
          f"{'iters':>5s} {'PCA':>8s}  first modes (explained variance)")
    for name in ("cylinder", "cube", "cheburashka", "wolf", "cow"):
        paths = sorted((folder / name).glob("*.obj"))
        if not paths:
            print(f"{name:12s} (absent)")
            continue
        verts, faces = load_keyframes(paths)
        w = vertex_weights(verts, faces)
        t0 = time.perf_counter()
        distance_matrix(verts, weights=w)
        t1 = time.perf_counter()
        mean = frechet_mean(verts, weights=w)
        t2 = time.perf_counter()
        pca = tangent_pca(verts, weights=w, mean=mean)
        t3 = time.perf_counter()
        ratios = ", ".join(f"{r:.1%}" for r in pca.explained_variance_ratio[:3])
        print(f"{name:12s} {len(verts):6d} {len(verts[0]):8d} {t1 - t0:9.3f}s {t2 - t1:7.3f}s "
              f"{mean.n_iter:5d} {t3 - t2:7.3f}s  {ratios}")


if __name__ == "__main__":
    main()
