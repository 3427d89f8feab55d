"""Mean square acceleration of the three methods on the paper-style examples.

    python benchmarks/bench_energy.py
"""

from __future__ import annotations

from morph import interpolate
from morph.curves import acceleration_energy
from morph.paper import paper_examples


def main() -> None:
    print(f"{'data':8s} {'optimal':>10s} {'alpha':>10s} {'geodesic':>10s}   (samples = 2000)")
    for name, (manifold, points) in paper_examples().items():
        e = [acceleration_energy(interpolate(manifold, points, method=m))
             for m in ("optimal", "alpha", "geodesic")]
        print(f"{name:8s} {e[0]:10.4f} {e[1]:10.4f} {e[2]:10.1f}")


if __name__ == "__main__":
    main()
