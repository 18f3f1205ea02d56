"""Throughput of the model library on one core.

Measures, over batches of ``--batch`` configurations (default 1e5):

- g(t) points per second (VHB 4910, ``exact`` and ``paper``),
- planar two-finger and three-finger (G1, G2, G3) triples per second, each configuration with
  its own offset/angle, time and force.

Run:  python benchmarks/bench_model.py [--batch 100000] [--repeats 15] [--json out.json]
Reports the median and the interquartile range of ``--repeats`` timed runs after a warm-up.
"""

from __future__ import annotations

import os

# One core: pin BLAS/OpenMP pools before numpy loads.
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from visco_gym.model import VHB4910  # noqa: E402
from visco_gym.model.cases import three_finger, two_finger  # noqa: E402

GOALS = {"g_points_per_s": 1e7, "two_finger_triples_per_s": 1e6, "three_finger_triples_per_s": 1e6}


def _median_rate(fn, n_items: int, repeats: int) -> tuple[float, float, float]:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    q1, med, q3 = np.percentile(times, [25, 50, 75])
    return n_items / med, n_items / q3, n_items / q1


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--batch", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args(argv)
    if args.batch < 1 or args.repeats < 1:
        parser.error("--batch and --repeats must be >= 1")

    rng = np.random.default_rng(args.seed)
    n = args.batch
    t = rng.uniform(0.0, 20.0, n)
    f_n = rng.uniform(1.0, 15.0, n)
    offset = rng.uniform(-0.03, 0.03, n)
    theta = rng.uniform(0.2, np.pi / 2, n)

    cases = {
        "g_points_per_s": lambda: VHB4910.g(t),
        "g_paper_points_per_s": lambda: VHB4910.g(t, creep="paper"),
        "two_finger_triples_per_s": lambda: two_finger(offset, t, f_n),
        "three_finger_triples_per_s": lambda: three_finger(theta, t, f_n),
    }
    results = {}
    cpu = platform.processor() or platform.machine()
    print(f"batch {n:,}, {args.repeats} repeats, numpy {np.__version__}, {cpu}, one thread")
    print(f"{'quantity':30s} {'median':>12s} {'IQR':>25s} {'goal':>10s}")
    for name, fn in cases.items():
        med, lo, hi = _median_rate(fn, n, args.repeats)
        goal = GOALS.get(name)
        verdict = "" if goal is None else ("met" if med >= goal else "MISSED")
        results[name] = {"median": med, "q1": lo, "q3": hi, "goal": goal}
        goal_s = f"{goal:.0e}" if goal else "-"
        print(f"{name:30s} {med:12.3e} {lo:12.3e}..{hi:.3e} {goal_s:>10s} {verdict}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"batch": n, "repeats": args.repeats, "results": results}, fh, indent=2)
    return results


if __name__ == "__main__":
    main()
