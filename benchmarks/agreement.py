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

For a tactile id also, at zero sensor noise over the same number of tasks with random
actions, the largest relative difference of a reading from the twin's among the episodes in
which both hold the object (and how many do), and for the optimum's placements on as many
tasks the share with the same survival and how far inside the admitted loads the disagreeing
ones lie (``tests/envs/test_tactile_pybullet.py`` asserts those).

Run:  python benchmarks/agreement.py [--tasks 200] [--env Preload-v0 ...] [--json out.json]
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
    held_to_the_end,
    optimum_outcomes,
    placement_edge,
    play_episode,
    play_policy,
    reached_test,
    reading_errors,
    same_outcome,
    zero_noise_episodes,
)
from visco_gym.policies import OptimalPolicy


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--tasks", type=int, default=200)
    parser.add_argument("--json", help="also write the results to this file")
    parser.add_argument("--env", nargs="+", help="only these PyBullet ids (default: every one)")
    args = parser.parse_args(argv)
    results = {}
    for family, twin_name in TWINS.items():
        if args.env and family not in args.env:
            continue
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
        }
        task = envs["twin"].unwrapped.task
        if hasattr(task, "sensor"):
            out.update(tactile_agreement(family, twin_name, task, args.tasks))
        out["seconds"] = time.perf_counter() - start
        results[family] = out
        print(family, json.dumps({k: round(v, 4) for k, v in out.items()}))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return results


def tactile_agreement(family: str, twin_name: str, task, tasks: int) -> dict:
    """The readings at zero noise and the optimum's placements against the twin."""
    fields = task.sensor.fields[:-1]
    episodes = zero_noise_episodes(family, twin_name, tasks)
    held = [steps for steps in episodes if held_to_the_end(steps)]
    errors = [e for steps in held for _, e, _, t in reading_errors(steps, fields) if t != 0.0]
    placements = optimum_outcomes(family, twin_name, tasks)
    apart = [placement_edge(b) for a, b in placements if a["survived"] != b["survived"]]
    return {
        "readings_held_episodes": len(held),
        "readings_largest_difference": float(max(errors)),
        "readings_median_difference": float(np.median(errors)),
        "optimum_same_survival": float(1.0 - len(apart) / tasks),
        "optimum_survival_sim": float(np.mean([a["survived"] for a, _ in placements])),
        "optimum_survival_twin": float(np.mean([b["survived"] for _, b in placements])),
        "disagreeing_largest_edge": float(max(apart, default=0.0)),
    }


if __name__ == "__main__":
    main()
