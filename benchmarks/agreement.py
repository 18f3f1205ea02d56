"""Validation figures of the PyBullet environments (the numbers behind the README's table).

For each PyBullet id, 200 seeded tasks with random actions (the same in every environment)
are played with fast-forward, with full stepping and by the analytic twin; printed: the
fraction of tasks on which the simulation agrees with its twin (both drop the object, or both
reach the test with G1-G3 within 10 % and the same survival), on which fast-forward and full
stepping reach the same survival, and on which their in-hand sags at the test differ by at most
5 % (median difference too); the agreement among the tasks both the simulation and the twin
carry to the test, the survival and drop rates; and for 10 seeds played with the optimum's
actions (firm grasps) the largest relative G1-G3 difference from the twin and the number with
the same survival. ``tests/envs/test_pybullet_agreement.py`` asserts the thresholds.

Run:  python benchmarks/agreement.py [--tasks 200] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import visco_gym  # noqa: F401
from visco_gym.envs.agreement import (
    TWINS,
    play_episode,
    play_policy,
    reached_test,
    same_outcome,
)
from visco_gym.policies import OptimalPolicy


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--tasks", type=int, default=200)
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args(argv)
    results = {}
    for family, twin_name in TWINS.items():
        start = time.perf_counter()
        envs = {
            "stepped": gym.make(f"visco_gym/{family}", timing={"fast_forward": False}),
            "fast": gym.make(f"visco_gym/{family}"),
            "twin": gym.make(f"visco_gym/{twin_name}"),
        }
        rows = [
            {k: play_episode(env, seed) for k, env in envs.items()} for seed in range(args.tasks)
        ]
        both = [r for r in rows if reached_test(r["fast"]) and reached_test(r["stepped"])]
        tested = [r for r in rows if reached_test(r["fast"]) and reached_test(r["twin"])]
        firm = [
            (
                play_policy(envs["fast"], OptimalPolicy(), s),
                play_policy(envs["twin"], OptimalPolicy(), s),
            )
            for s in range(10)
        ]
        sag = np.array([abs(r["fast"]["sag"] / r["stepped"]["sag"] - 1) for r in both])
        out = {
            "fast_agrees_with_twin": float(
                np.mean([same_outcome(r["fast"], r["twin"]) for r in rows])
            ),
            "stepped_agrees_with_twin": float(
                np.mean([same_outcome(r["stepped"], r["twin"]) for r in rows])
            ),
            "same_survival_fast_stepped": float(
                np.mean([r["fast"]["survived"] == r["stepped"]["survived"] for r in rows])
            ),
            "sag_within_5_percent": float(np.mean(sag <= 0.05)),
            "sag_median_difference": float(np.median(sag)),
            "tested_in_both": len(both),
            "survival_rate_sim": float(np.mean([r["fast"]["survived"] for r in rows])),
            "survival_rate_twin": float(np.mean([r["twin"]["survived"] for r in rows])),
            "drop_rate_sim": float(np.mean([bool(r["fast"]["dropped"]) for r in rows])),
            "drop_rate_twin": float(np.mean([bool(r["twin"]["dropped"]) for r in rows])),
            "tested_in_sim_and_twin": len(tested),
            "fast_agrees_with_twin_among_tested": float(
                np.mean([same_outcome(r["fast"], r["twin"]) for r in tested])
            ),
            "firm_largest_g_difference": float(
                max(abs(a[k] / b[k] - 1) for a, b in firm for k in ("G1", "G2", "G3"))
            ),
            "firm_same_survival": int(
                sum(bool(a["survived"]) == bool(b["survived"]) for a, b in firm)
            ),
            "seconds": time.perf_counter() - start,
        }
        results[family] = out
        print(family, json.dumps({k: round(v, 4) for k, v in out.items()}))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return results


if __name__ == "__main__":
    main()
