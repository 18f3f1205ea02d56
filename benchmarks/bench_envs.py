"""Throughput of the environments on one core.

For each analytic id: steps/s of one environment made with ``gymnasium.make`` (a step that ends
an episode includes the ``reset`` of the next, as a training loop does), and env-steps/s of the
native vector environment (``make_vec(..., vectorization_mode="vector_entry_point")``) with
``--num-envs`` environments in both autoreset modes.

Run:  python benchmarks/bench_envs.py [--num-envs 1024] [--repeats 7] [--json out.json]
Medians of ``--repeats`` timed runs after a warm-up.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import visco_gym  # noqa: E402

GOALS = {"single_steps_per_s": 20_000, "vector_env_steps_per_s": 1_000_000}


def _median(fn, repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def bench_single(env_id: str, steps: int, repeats: int) -> float:
    env = gym.make(env_id)
    actions = (
        np.random.default_rng(0).uniform(-1, 1, (steps, *env.action_space.shape)).astype(np.float32)
    )
    env.reset(seed=0)

    def run():
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()

    return steps / _median(run, repeats)


def bench_vector(env_id: str, num_envs: int, steps: int, repeats: int, mode: str) -> float:
    env = gym.make_vec(
        env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", autoreset_mode=mode
    )
    shape = env.action_space.shape
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, *shape)).astype(np.float32)
    env.reset(seed=0)

    def run():
        for a in actions:
            env.step(a)

    return steps * num_envs / _median(run, repeats)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args(argv)
    results = {}
    n = args.num_envs
    for name in visco_gym.ENVIRONMENTS:
        if "Analytic" not in name:
            continue
        env_id = f"visco_gym/{name}"
        single = bench_single(env_id, 4000, args.repeats)
        same = bench_vector(env_id, args.num_envs, 100, args.repeats, "SameStep")
        nxt = bench_vector(env_id, args.num_envs, 100, args.repeats, "NextStep")
        results[env_id] = {
            "single_steps_per_s": single,
            "vector_same_step": same,
            "vector_next_step": nxt,
        }
        print(f"{env_id}")
        goal_single, goal_vector = GOALS["single_steps_per_s"], GOALS["vector_env_steps_per_s"]
        print(f"  single (gym.make)        {single:12,.0f} steps/s      goal {goal_single:,}")
        print(f"  vector x{n} SameStep    {same:12,.0f} env-steps/s  goal {goal_vector:,}")
        print(f"  vector x{n} NextStep    {nxt:12,.0f} env-steps/s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    return results


if __name__ == "__main__":
    main()
