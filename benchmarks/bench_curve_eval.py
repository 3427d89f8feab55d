"""Evaluate a C1 curve through 20 points on S^2 at 10,000 times, in one vectorised call.

Reports the time per evaluated point next to one numpy ``sin`` over the same number of values,
measured in the same run.

    python benchmarks/bench_curve_eval.py
"""

from __future__ import annotations

import numpy as np
from _timing import best_time

from morph import Sphere, interpolate


def main() -> None:
    rng = np.random.default_rng(0)
    m = Sphere(2)
    x = rng.normal(size=(20, 3))
    pts = [x[0] / np.linalg.norm(x[0])]
    for step in rng.normal(size=(19, 3)):
        pts.append(m.exp(pts[-1], 0.6 * m.to_tangent(pts[-1], step)))
    times = np.cumsum(np.r_[0.0, rng.uniform(0.5, 1.5, 19)])
    ts = np.linspace(times[0], times[-1], 10_000)
    curve = interpolate(m, np.array(pts), times=times)
    values = rng.uniform(size=10_000)

    t_curve = best_time(lambda: curve(ts), repeat=9)
    t_sin = best_time(lambda: np.sin(values), repeat=9, number=20)
    t_build = best_time(lambda: interpolate(m, np.array(pts), times=times), repeat=5)
    print(f"curve(ts), 10,000 points on S^2, 20 data points: {t_curve * 1e3:8.3f} ms"
          f"  ({t_curve / 1e4 * 1e9:7.1f} ns / point)")
    print(f"np.sin over 10,000 values:                       {t_sin * 1e3:8.3f} ms"
          f"  ({t_sin / 1e4 * 1e9:7.1f} ns / value)")
    print(f"ratio curve / sin: {t_curve / t_sin:.0f}x")
    print(f"building the curve (method='optimal'):           {t_build * 1e3:8.3f} ms")


if __name__ == "__main__":
    main()
