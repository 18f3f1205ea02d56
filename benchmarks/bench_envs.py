"""Throughput of the environments on one core.

For each analytic id: steps/s of one environment made with ``gymnasium.make`` (a step that ends
an episode includes the ``reset`` of the next, as a training loop does), and env-steps/s of the
native vector environment (``make_vec(..., vectorization_mode="vector_entry_point")``) with
``--num-envs`` environments in both autoreset modes.

For each PyBullet id, with quasi-static fast-forward (the default) and with full 1 kHz
stepping: episodes/s, env-steps/s and physics steps/s over seeded episodes with random actions
(resets included), and the raw ``stepSimulation`` time of the same episodes (the same run
again with every ``stepSimulation`` call timed): the ratio of the two is what the
environment's own Python adds to the physics.

Run:  python benchmarks/bench_envs.py [--num-envs 1024] [--repeats 7] [--json out.json]
Medians of ``--repeats`` timed runs after a warm-up (three for the PyBullet ids).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from timing import median_time  # noqa: E402  (benchmarks/timing.py, beside this script)

import visco_gym  # noqa: E402
import visco_gym.sim.pybullet  # noqa: E402  (imports PyBullet, quietly)

pybullet = sys.modules["pybullet"]  # its stepSimulation is timed call by call below

GOALS = {
    "single_steps_per_s": 20_000,
    "vector_env_steps_per_s": 1_000_000,
    "stepped_over_raw": 1.3,  # fully stepped episode time / its raw stepSimulation time
    "preload_fast_episodes_per_s": 10,
}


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

    return steps / median_time(run, repeats)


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

    return steps * num_envs / median_time(run, repeats)


def _episodes(env, seeds) -> tuple[int, int]:
    """Play one episode per seed; (env steps, physics steps)."""
    env_steps = physics = 0
    for seed in seeds:
        env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        while True:
            a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
            *_, terminated, truncated, info = env.step(a)
            env_steps += 1
            if terminated or truncated:
                physics += info["physics_steps"]
                break
    return env_steps, physics


def bench_simulated(env_id: str, fast_forward: bool, episodes: int, repeats: int) -> dict:
    env = gym.make(env_id, timing={"fast_forward": fast_forward})
    seeds = range(episodes)
    _episodes(env, range(2))  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        env_steps, physics = _episodes(env, seeds)
        times.append(time.perf_counter() - start)
    wall = float(np.median(times))
    # The same episodes again, timing only the physics.
    raw = [0.0]
    step = pybullet.stepSimulation

    def timed(**kwargs):
        t = time.perf_counter()
        step(**kwargs)
        raw[0] += time.perf_counter() - t

    raws = []
    pybullet.stepSimulation = timed
    try:
        for _ in range(repeats):
            raw[0] = 0.0
            _episodes(env, seeds)
            raws.append(raw[0])
    finally:
        pybullet.stepSimulation = step
    env.close()
    raw_time = float(np.median(raws))
    return {
        "episodes_per_s": episodes / wall,
        "env_steps_per_s": env_steps / wall,
        "physics_steps_per_s": physics / wall,
        "physics_steps_per_episode": physics / episodes,
        "raw_step_simulation_per_s": physics / raw_time,
        "episode_over_raw": wall / raw_time,
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", help="also write the results to this file")
    parser.add_argument("--env", action="append", help="only these ids (default: every id)")
    args = parser.parse_args(argv)
    results = {}
    n = args.num_envs
    specs = visco_gym.TASKS.values()  # every registered task's record
    wanted = (lambda env_id: True) if not args.env else (lambda env_id: env_id in args.env)
    for env_id in (spec.analytic_id for spec in specs if wanted(spec.analytic_id)):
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
    simulated = (spec.simulated_id for spec in specs if spec.simulated_id is not None)
    for env_id in (env_id for env_id in simulated if wanted(env_id)):
        results[env_id] = {}
        print(f"{env_id}")
        for fast_forward, episodes in ((True, 40), (False, 12)):
            r = bench_simulated(env_id, fast_forward, episodes, 3)
            label = "fast-forward" if fast_forward else "full stepping"
            results[env_id][label] = r
            print(
                f"  {label:13s} {r['episodes_per_s']:7.1f} episodes/s "
                f"{r['env_steps_per_s']:8.1f} env-steps/s "
                f"{r['physics_steps_per_s']:9,.0f} physics steps/s "
                f"({r['physics_steps_per_episode']:,.0f} per episode); raw stepSimulation "
                f"{r['raw_step_simulation_per_s']:9,.0f}/s; episode / raw "
                f"{r['episode_over_raw']:.2f}"
            )
        print(
            f"  goals: full stepping episode / raw <= {GOALS['stepped_over_raw']}; "
            f"Preload-v0 fast-forward >= {GOALS['preload_fast_episodes_per_s']} episodes/s"
        )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    return results


if __name__ == "__main__":
    main()
