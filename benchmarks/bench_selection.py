"""Can the keyframes alone choose the method? Leave-one-out selection on captured motion
(issue 23).

    python benchmarks/bench_selection.py [NAME ...] [--probes 6] [--margin 1.1]

For each configuration of ``bench_captures.py`` (same sequences, spacings, held-out frames),
every candidate method is rebuilt without each of up to ``--probes`` inner keyframes in turn
and judged by how well it predicts the keyframe left out, at its time (raw RMS, % of the
diagonal): the classical leave-one-out criterion, with no ground truth. The rules compared:

- the default (the deformation space, tension 0);
- the candidate (C1 methods: vertex spline, Kendall, deformation, and both spaces with
  ``tension="auto"``) that predicts the left-out keyframes best;
- Kendall or deformation, whichever predicts them best;
- deformation unless Kendall predicts them better by the factor ``--margin``.

Each rule's held-out error is divided by the best of the four baselines (linear, vertex
spline, Kendall, deformation), as in ``bench_captures.py``. Configurations whose keyframes
cannot be left out (three keyframes round a loop, four on an open curve) keep the default.
Quality only: nothing is timed.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from bench_captures import BASELINES, METHODS, configurations, errors
from captures import CAPTURES, load_capture

from morph.geometry import unique_edges

CANDIDATES = ("vertex spline", "Kendall", "deformation", "Kendall auto", "deformation auto")


def probes_of(k: int, closed: bool, most: int) -> list[int]:
    """Inner keyframes that can be left out (open curves: two others on each side)."""
    probes = list(range(k)) if closed and k > 3 else list(range(2, k - 2))
    if len(probes) > most:
        probes = [probes[i] for i in np.linspace(0, len(probes) - 1, most).round().astype(int)]
    return probes


def left_out_error(method: str, keys, faces, times, closed, probes) -> float:
    """RMS error of predicting each probe keyframe from the others (data units)."""
    se = 0.0
    for j in probes:
        rest = [i for i in range(len(keys)) if i != j]
        if closed:  # the loop without j, starting after it if j is the first
            t = np.r_[times[rest], times[-1] + (times[1] if j == 0 else 0.0)]
            tj = times[j] if j else times[-1]
        else:
            t, tj = times[rest], times[j]
        morph = METHODS[method]([keys[i] for i in rest], faces, t, closed)
        se += ((morph.frames(np.array([tj]))[0] - keys[j]) ** 2).sum(-1).mean()
    return math.sqrt(se / len(probes))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*", default=list(CAPTURES))
    ap.add_argument("--probes", type=int, default=6)
    ap.add_argument("--margin", type=float, default=1.1)
    ap.add_argument("--frames", type=int, default=97)
    args = ap.parse_args()
    rules = {
        "default (deformation)": lambda loo: "deformation",
        "best left-out prediction": lambda loo: min(CANDIDATES, key=loo.get),
        "Kendall or deformation": lambda loo: min(("Kendall", "deformation"), key=loo.get),
        f"deformation unless Kendall by {args.margin:g}x": lambda loo: (
            "Kendall" if loo["Kendall"] * args.margin < loo["deformation"] else "deformation"),
    }
    ratios: dict[str, list[float]] = {r: [] for r in rules}
    beats: dict[str, int] = dict.fromkeys(rules, 0)
    print("| sequence | s | K | best (held out) | " + " | ".join(rules) + " |")
    print("|---|---|---|---|" + "---|" * len(rules))
    for name in args.names:
        if load_capture(name) is None:
            print(f"| {name} | not cached: skipped |")
            continue
        spacings = [3, 4, 6, 8] if CAPTURES[name][1] else [4, 8, 16]
        for s, keys, faces, times, closed, ts, truth in configurations(name, args.frames,
                                                                        spacings):
            e = unique_edges(faces)
            needed = set(BASELINES) | set(CANDIDATES)
            held = {m: errors(METHODS[m](list(keys), faces, times, closed).frames(ts), truth,
                              e)[0] for m in needed}
            best = min(BASELINES, key=held.get)
            probes = probes_of(len(keys), closed, args.probes)
            loo = ({m: left_out_error(m, keys, faces, times, closed, probes)
                    for m in CANDIDATES} if probes else None)
            cells = []
            for rule, choose in rules.items():
                pick = choose(loo) if loo else "deformation"
                ratios[rule].append(held[pick] / held[best])
                beats[rule] += held[pick] < held["linear"]
                cells.append(f"{pick} {held[pick] / held[best]:.3f}")
            print(f"| {name} | {s} | {len(keys)} | {best} {held[best]:.2f} | "
                  + " | ".join(cells) + " |", flush=True)
    print()
    print("| rule | within 2% of the best | geometric mean | worst | better than linear |")
    print("|---|---|---|---|---|")
    for rule, r in ratios.items():
        if r:
            geo = math.exp(sum(map(math.log, r)) / len(r))
            print(f"| {rule} | {sum(x <= 1.02 for x in r)} / {len(r)} | {geo:.3f} | "
                  f"{max(r):.3f} | {beats[rule]} / {len(r)} |")


if __name__ == "__main__":
    main()
