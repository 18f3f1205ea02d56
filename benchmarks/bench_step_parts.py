"""Where the time of a vector step goes: each part of a tactile step left out in turn.

A diagnostic beside ``bench_envs.py`` (which measures the goals): for each tactile analytic id,
the time of one ``SameStep`` step of ``--num-envs`` environments with random actions, whole and
with one part replaced by a stub, in the same process and alternated round by round so that
the differences are measured under the same load:

- ``test``: the placement (Tactile Preload) or insertion (Tactile Regrasp) test of the
  environments that carry, i.e. :func:`visco_gym.tasks.common.where_needed`, answered with its
  fill values;
- ``noise``: the reading's Box-Muller deviates, :func:`visco_gym.tasks.tactile.deviates`, as
  zeros;
- ``metrics``: the grasp metrics G1-G3, :func:`visco_gym.model.grasp.planar_metrics`, as a copy
  of an entry;
- ``queue``: the restarts' queue of episodes drawn ahead (``AnalyticVectorEnv._take``), with
  ``DIRECT_DRAW`` at 0: every batch of restarts drawn directly, as before 0.13.8 (the same
  episodes); its part is negative, what the queue saves.

A stub but the queue's changes the episodes (a zero noise reads other values, a skipped test
never drops), so the differences are what each part costs in these runs, not an exact
decomposition.

Then the shares of the unchanged step, timed in place (a clock around each part; nested parts
are shares of the whole step too): the restarts of the finished episodes
(``AnalyticVectorEnv._restart``), the task's decision, measurement (with, inside it, the
placement or insertion test and the noise) and score, the observation, the actions' check and
the ``info`` layout; the rest is the environment's own glue.

With ``--scaling`` instead: the step's time at 256 to 4096 environments (alternated round by
round, medians) and its least-squares line ``t = fixed + per_env n``: the fixed part is what a
step costs whatever the batch (numpy calls, the interpreter, the restarts' and tests' calls on
a few rows), the slope what each environment adds (the arithmetic itself); the goal of
1e6 env-steps/s at ``--num-envs`` needs ``fixed + per_env n <= n / 1e6``.

Run:  python benchmarks/bench_step_parts.py [--num-envs 1024] [--steps 200] [--rounds 7]
      [--json out.json] [--scaling]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import contextlib  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import visco_gym  # noqa: E402, F401  (registers the ids)
from visco_gym.envs import analytic  # noqa: E402
from visco_gym.tasks import common, tactile, tactile_preload, tactile_regrasp  # noqa: E402

IDS = ("visco_gym/TactilePreloadAnalytic-v0", "visco_gym/TactileRegraspAnalytic-v0")


def _skip_test(mask, compute, fill, xp):
    return {key: np.full(np.shape(mask), value, dtype=float) for key, value in fill.items()}


def _zero_noise(params, tick, xp=None, count=tactile.NOISE_PER_READING):
    return np.zeros((count, np.size(params["noise_key"])))


def _no_metrics(entries, pivots=None, xp=None):
    return entries[0], entries[0], entries[0]


STUBS = {  # part -> [(module, name, stub)]
    "test": [(common, "where_needed", _skip_test)],
    "noise": [(tactile, "deviates", _zero_noise)],
    "metrics": [
        (tactile_preload, "planar_metrics", _no_metrics),
        (tactile_regrasp, "planar_metrics", _no_metrics),
    ],
    "queue": [(analytic, "DIRECT_DRAW", 0)],  # every batch of restarts drawn directly
}


@contextlib.contextmanager
def stubbed(part: str | None):
    """Replace one part by its stub while the block runs (None: nothing replaced)."""
    saved = [(module, name, getattr(module, name)) for module, name, _ in STUBS.get(part, [])]
    try:
        for module, name, stub in STUBS.get(part, []):
            setattr(module, name, stub)
        yield
    finally:
        for module, name, original in saved:
            setattr(module, name, original)


def step_time(env_id: str, num_envs: int, steps: int, part: str | None) -> float:
    """Seconds per vector step over ``steps`` seeded random steps, ``part`` stubbed."""
    with stubbed(part):
        env = gym.make_vec(
            env_id,
            num_envs=num_envs,
            vectorization_mode="vector_entry_point",
            autoreset_mode="SameStep",
        )
        shape = env.action_space.shape
        actions = np.random.default_rng(0).uniform(-1, 1, (steps, *shape)).astype(np.float32)
        env.reset(seed=0)
        for action in actions[:10]:  # warm-up
            env.step(action)
        start = time.perf_counter()
        for action in actions:
            env.step(action)
        return (time.perf_counter() - start) / steps


# part -> (owner, attribute): a module function, an environment method ("env") or a task
# method ("task"); indented names are nested in the part above them
SHARES = {
    "restarts": ("env", "_restart"),
    "decide": ("task", "decide"),
    "measure": ("task", "measure"),
    "  test": (common, "where_needed"),
    "  noise": (tactile, "deviates"),
    "score": ("task", "score"),
    "observation": ("env", "_observation"),
    "action check": (analytic, "check_action_columns"),
    "info layout": (analytic, "_stack_info"),
}


def step_shares(env_id: str, num_envs: int, steps: int) -> dict:
    """Seconds per vector step spent in each part of :data:`SHARES`, and ``"whole"``."""
    env = gym.make_vec(
        env_id,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode="SameStep",
    )
    inner = env.unwrapped
    spent = dict.fromkeys(SHARES, 0.0)
    saved = []

    def timed(part, function):
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                spent[part] += time.perf_counter() - start

        return wrapper

    for part, (owner, name) in SHARES.items():
        if owner == "env" or owner == "task":  # on the instance: its class stays as it is
            target = inner if owner == "env" else inner.task
            setattr(target, name, timed(part, getattr(target, name)))
        else:
            saved.append((owner, name, getattr(owner, name)))
            setattr(owner, name, timed(part, getattr(owner, name)))
    try:
        shape = env.action_space.shape
        actions = np.random.default_rng(0).uniform(-1, 1, (steps, *shape)).astype(np.float32)
        env.reset(seed=0)
        for action in actions[:10]:  # warm-up
            env.step(action)
        spent.update(dict.fromkeys(spent, 0.0))
        start = time.perf_counter()
        for action in actions:
            env.step(action)
        whole = time.perf_counter() - start
    finally:
        for owner, name, original in saved:
            setattr(owner, name, original)
    return {"whole": whole / steps, **{part: t / steps for part, t in spent.items()}}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--json", help="write the medians (s per step) here")
    parser.add_argument(
        "--scaling",
        action="store_true",
        help="instead: the step's time over batch sizes, its fixed part and slope",
    )
    args = parser.parse_args(argv)
    if args.num_envs < 1 or args.steps < 1 or args.rounds < 1:
        parser.error(
            f"--num-envs, --steps and --rounds must be positive, got {args.num_envs}, "
            f"{args.steps}, {args.rounds}"
        )
    if args.scaling:
        return _report(scaling(args.num_envs, args.steps, args.rounds), args.json)
    parts = [None, *STUBS]
    results = {}
    for env_id in IDS:
        times = {part: [] for part in parts}
        for _ in range(args.rounds):  # alternated: each round measures every variant once
            for part in parts:
                times[part].append(step_time(env_id, args.num_envs, args.steps, part))
        medians = {part or "whole": float(np.median(t)) for part, t in times.items()}
        results[env_id] = medians
        whole = medians["whole"]
        print(f"{env_id}  x{args.num_envs}, SameStep, median of {args.rounds}")
        print(f"  whole step            {whole * 1e6:8.0f} us")
        for part in STUBS:
            saved = whole - medians[part]
            left_out = medians[part] * 1e6
            print(f"  {part:<8} left out  {left_out:8.0f} us  (the part ~{saved * 1e6:.0f} us)")
        shares = [step_shares(env_id, args.num_envs, args.steps) for _ in range(args.rounds)]
        timed = {key: float(np.median([s[key] for s in shares])) for key in shares[0]}
        results[env_id]["shares"] = timed
        print(f"  shares of the step, timed in place (median of {args.rounds}):")
        for part in SHARES:
            share = timed[part] / timed["whole"]
            print(f"    {part:<14} {timed[part] * 1e6:8.0f} us  {100 * share:5.1f} %")
    return _report(results, args.json)


def _report(results: dict, path: str | None) -> dict:
    if path:
        with open(path, "w") as f:
            json.dump(results, f, indent=2)
    return results


SIZES = (256, 512, 1024, 2048, 4096)
GOAL = 1e6  # env-steps/s


def scaling(num_envs: int, steps: int, rounds: int) -> dict:
    """Per tactile id: seconds per step at each of :data:`SIZES` and their straight line."""
    results = {}
    for env_id in IDS:
        times = {n: [] for n in SIZES}
        for _ in range(rounds):  # alternated: each round measures every size once
            for n in SIZES:
                times[n].append(step_time(env_id, n, steps, None))
        medians = {n: float(np.median(t)) for n, t in times.items()}
        per_env, fixed = np.polyfit(list(medians), list(medians.values()), 1)
        at = fixed + per_env * num_envs
        results[env_id] = {
            "seconds_per_step": {str(n): t for n, t in medians.items()},
            "fixed_s": float(fixed),
            "per_env_s": float(per_env),
        }
        print(f"{env_id}  SameStep, median of {rounds} per size")
        for n, t in medians.items():
            print(f"  x{n:<5} {t * 1e6:8.0f} us per step  {n / t:12,.0f} env-steps/s")
        print(
            f"  line: {fixed * 1e6:.0f} us per step + {per_env * 1e9:.0f} ns per environment; "
            f"at x{num_envs} the fixed part is {100 * fixed / at:.0f} % of the step"
        )
        print(
            f"  the goal at x{num_envs} needs a step <= {num_envs / GOAL * 1e6:.0f} us; the "
            f"slope alone allows {1 / per_env:,.0f} env-steps/s"
        )
    return results


if __name__ == "__main__":
    main()
