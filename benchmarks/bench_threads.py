"""BLAS threads and side-by-side processes (issue 21): ``frames`` at N = 100k (F = 300, K = 6),
one process alone against two at once (as ``--jobs``, Dask workers or a user's batch script run
them). ``frames`` runs its products on one BLAS thread (morph.machine.FRAME_BLAS_THREADS); the
linear blend's raw GEMM beside it runs with OpenBLAS's default, a thread per core, and with one
thread, for contrast.

    python benchmarks/bench_threads.py

Each process builds the morph, waits until every process is ready (a file barrier), then times
``frames`` 12 times and reports the median. Nothing else may run meanwhile.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

WORKER = r'''
import json, sys, time
from pathlib import Path
import numpy as np
sys.path.insert(0, {bench!r})
from _meshes import tube_keyframes
from morph import MeshMorph, VertexBlend
from threadpoolctl import threadpool_info, threadpool_limits
threads, barrier, n_procs = int(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3])
which = sys.argv[5]
keys, faces = tube_keyframes(100_000, 6)
m = MeshMorph(keys, faces, space="kendall")
ts = m.sample_times(300)
w = VertexBlend(keys, faces).blend_weights(ts)
flat = np.stack(keys).reshape(6, -1)
limit = threadpool_limits(threads) if threads else threadpool_limits(None)
with limit:
    m.frames(ts); w @ flat
    (barrier / f"ready-{{sys.argv[4]}}").touch()
    while len(list(barrier.glob("ready-*"))) < n_procs:
        time.sleep(0.01)
    work = (lambda: m.frames(ts)) if which == "morph" else (lambda: w @ flat)
    times = []
    for _ in range(12):
        t = time.perf_counter(); work(); times.append(time.perf_counter() - t)
    blas = [i.get("num_threads") for i in threadpool_info() if i.get("user_api") == "blas"]
print(json.dumps({{"time": float(np.median(times)), "blas_threads": blas}}))
'''


def run(threads: int, n_procs: int, which: str) -> list[dict]:
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "worker.py"
        script.write_text(WORKER.format(bench=str(Path(__file__).parent)))
        procs = [subprocess.Popen([sys.executable, str(script), str(threads), tmp, str(n_procs),
                                   str(i), which], stdout=subprocess.PIPE, text=True)
                 for i in range(n_procs)]
        return [json.loads(p.communicate(timeout=600)[0]) for p in procs]


def main() -> None:
    print("N = 100k (F = 300, K = 6), median of 12, per process; ratio = two side by side / "
          "alone:")
    cases = (("morph", 0, "morph frames() (one BLAS thread inside)"),
             ("blend", 0, "blend's raw GEMM, OpenBLAS's default threads"),
             ("blend", 1, "blend's raw GEMM, one BLAS thread"))
    for which, threads, label in cases:
        alone = run(threads, 1, which)[0]
        pair = run(threads, 2, which)
        worst = max(p["time"] for p in pair)
        each = ", ".join(f"{p['time'] * 1e3:.1f}" for p in pair)
        print(f"  {label}: alone {alone['time'] * 1e3:6.1f} ms; side by side {each} ms: "
              f"{worst / alone['time']:.2f}x")
        time.sleep(1)


if __name__ == "__main__":
    main()
