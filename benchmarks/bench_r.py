"""morph beside R's shapes package (issue 24): the same computations, side by side.

    python benchmarks/bench_r.py [--specimens 2000] [--landmarks 50]

Random 3-D configurations (a mean shape plus noise, seed 0) are written once as a TPS file; R
(``Rscript``, one thread: R's reference BLAS) times ``procGPA(x, scale = TRUE)`` (full GPA at its
default tolerance), the pairwise ``riemdist`` of the first 200 specimens and
``testmeanshapes`` of the two halves without permutations; morph, in this process (one BLAS
thread, as it runs its products), times ``procrustes(scaling="full")``, ``distance_matrix`` of
the same 200 and ``mean_shape_test(permutations=0)``, and the largest differences of the
results are printed. Run alone: nothing else may be timed at once. Needs Rscript and shapes.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from morph import distance_matrix, procrustes, shape_distance
from morph.analysis import mean_shape_test
from morph.io import load_landmarks, write_tps

R_SCRIPT = r"""
suppressMessages(library(shapes))
args <- commandArgs(trailingOnly = TRUE)
raw <- as.matrix(read.table(args[1]))
k <- as.integer(args[2]); n <- nrow(raw)
x <- array(0, c(k, 3, n))
for (i in 1:n) x[, , i] <- matrix(raw[i, ], k, 3, byrow = TRUE)
f17 <- function(v) formatC(v, digits = 17, format = "g")
t0 <- proc.time()[["elapsed"]]
g <- procGPA(x, scale = TRUE, pcaoutput = FALSE)
t1 <- proc.time()[["elapsed"]]
m <- min(n, 200); d <- matrix(0, m, m)
for (i in 1:(m - 1)) for (j in (i + 1):m) d[i, j] <- riemdist(x[, , i], x[, , j])
t2 <- proc.time()[["elapsed"]]
h <- n %/% 2
tm <- testmeanshapes(x[, , 1:h], x[, , (h + 1):n], resamples = 0)
t3 <- proc.time()[["elapsed"]]
cat("TIMES", t1 - t0, t2 - t1, t3 - t2, "\n")
cat("MSHAPE", f17(as.vector(t(g$mshape))), "\n")
cat("D", f17(as.vector(d + t(d))), "\n")
cat("H", f17(c(tm$H, tm$G)), "\n")
"""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--specimens", type=int, default=2000)
    ap.add_argument("--landmarks", type=int, default=50)
    args = ap.parse_args()
    if shutil.which("Rscript") is None:
        raise SystemExit("Rscript is not installed (apt-get install r-base-core r-cran-shapes)")
    rng = np.random.default_rng(0)
    n, k = args.specimens, args.landmarks
    base = rng.normal(size=(k, 3))
    x = base + 0.05 * rng.normal(size=(n, k, 3))
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "raw.txt"
        np.savetxt(raw, x.reshape(n, -1), fmt="%.17g")
        script = Path(tmp) / "bench.R"
        script.write_text(R_SCRIPT)
        start = time.perf_counter()
        out = subprocess.run(["Rscript", str(script), str(raw), str(k)], capture_output=True,
                             text=True, check=True).stdout
        r_wall = time.perf_counter() - start
        tps = Path(tmp) / "x.tps"
        write_tps(tps, x, [f"s{i}" for i in range(n)])
        x = load_landmarks(tps).coords
    rows = {line.split()[0]: np.array(line.split()[1:], dtype=float)
            for line in out.splitlines() if line.split() and line.split()[0] in
            ("TIMES", "MSHAPE", "D", "H")}
    r_gpa, r_dist, r_test = rows["TIMES"]
    m = min(n, 200)
    with threadpool_limits(1, user_api="blas"):
        t0 = time.perf_counter()
        gpa = procrustes(x, scaling="full")
        t1 = time.perf_counter()
        d = distance_matrix(x[:m])
        t2 = time.perf_counter()
        h = n // 2
        test = mean_shape_test(x[:h], x[h:], permutations=0)
        t3 = time.perf_counter()
    mean_gap = shape_distance(gpa.consensus, rows["MSHAPE"].reshape(k, 3))
    dist_gap = np.abs(d - rows["D"].reshape(m, m, order="F")).max()
    test_gap = np.abs(np.array([test.H, test.G]) / rows["H"] - 1).max()
    print(f"{n} specimens x {k} landmarks in 3-D (Rscript wall time {r_wall:.1f} s in all)")
    print("| computation | R shapes s | morph s | R / morph | largest difference |")
    print("|---|---|---|---|---|")
    print(f"| full GPA (procGPA / procrustes) | {r_gpa:.2f} | {t1 - t0:.3f} | "
          f"{r_gpa / (t1 - t0):.0f}x | mean shapes {mean_gap:.1e} rad apart (R's tol 1e-5) |")
    print(f"| {m * (m - 1) // 2} distances (riemdist / distance_matrix) | {r_dist:.2f} | "
          f"{t2 - t1:.3f} | {r_dist / (t2 - t1):.0f}x | {dist_gap:.1e} rad |")
    print(f"| two-sample test (testmeanshapes / mean_shape_test) | {r_test:.2f} | "
          f"{t3 - t2:.3f} | {r_test / (t3 - t2):.0f}x | H, G relative {test_gap:.1e} |")


if __name__ == "__main__":
    main()
