"""Whole vector steps with a few functions as a git revision has them, in one process.

For an optimization of a few functions: two native vector environments of one id step the same
seeded episodes with the same random actions, one with the functions of this tree, the other
with those of ``--rev`` (each module's source at that revision run into a copy of the module,
its functions set in place of the current ones while that environment steps), in alternating
chunks of ``--chunk`` steps, ``--rounds`` pairs of chunks. Reported: whether both give the same
observations, rewards and ``info`` arrays over the first 150 steps, the CPU time per step of
each (medians) and the median of the paired ratios, ``rev / this tree`` (> 1: faster here),
with its quartiles. ``--single``: single environments (``gymnasium.make``, a finished
episode reset at once, as ``bench_envs.py`` steps them) instead, in chunks of 1000 steps.

Alternating in one process keeps both sides under the same load at a fine grain: on these
shared machines a null comparison (no function changed) gives x1.00 with quartiles of +-2 %,
where ``compare_envs.py --cpu`` (a fresh process per tree and round) saw single rounds range
x0.6-1.7 in the same hour. What it cannot compare: module constants and helpers that only one
revision has (both sides use this tree's), and changes outside the named functions.

Run:  python benchmarks/ab_functions.py --env visco_gym/TactilePreloadAnalytic-v0
      --functions visco_gym.tasks.common:mirror_pads_interval,visco_gym.tasks.tactile:deviates
      [--rev HEAD] [--mode SameStep] [--num-envs 1024] [--rounds 40] [--chunk 40] [--single]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import importlib  # noqa: E402
import pathlib  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402
import types  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import visco_gym  # noqa: E402, F401  (registers the ids)

ROOT = pathlib.Path(__file__).resolve().parents[1]
CHECKED_STEPS = 150


def _module_at(name: str, rev: str) -> types.ModuleType:
    """Return a copy of module ``name`` run from its source at git revision ``rev``."""
    try:
        module = importlib.import_module(name)
    except ModuleNotFoundError:
        raise SystemExit(f"--functions: no module {name!r}") from None
    path = pathlib.Path(module.__file__).resolve().relative_to(ROOT).as_posix()
    shown = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{rev}:{path}"], capture_output=True, text=True
    )
    if shown.returncode:
        raise SystemExit(f"--rev {rev}: no {path} there ({shown.stderr.strip()})")
    copy = types.ModuleType(name)
    copy.__package__, copy.__file__ = module.__package__, module.__file__
    exec(compile(shown.stdout, f"{path}@{rev}", "exec"), copy.__dict__)
    return copy


def _slots(functions: str, rev: str) -> list[tuple[object, str, object, object]]:
    """Return ``(owner, attribute, this tree's, rev's)`` for each ``module:qualname``."""
    copies: dict[str, types.ModuleType] = {}
    slots = []
    for target in functions.split(","):
        name, _, qualname = target.partition(":")
        if not qualname:
            raise SystemExit(f"--functions: {target!r} is not module:qualname")
        copies.setdefault(name, _module_at(name, rev))
        here, there = importlib.import_module(name), copies[name]
        *owners, attribute = qualname.split(".")
        for owner in owners:
            here, there = getattr(here, owner), getattr(there, owner)
        # a class's own entries as they are (a staticmethod stays one)
        if isinstance(here, type):
            new, old = here.__dict__.get(attribute), there.__dict__.get(attribute)
        else:
            new, old = getattr(here, attribute, None), getattr(there, attribute, None)
        if new is None or old is None:
            raise SystemExit(f"--functions: {target} is missing at one of the revisions")
        slots.append((here, attribute, new, old))
    return slots


def _use(slots, side: int) -> None:
    for owner, attribute, *versions in slots:
        setattr(owner, attribute, versions[side])


def _same(ours, theirs) -> bool:
    for a, b in zip(ours, theirs, strict=True):
        if not (np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])):
            return False
        if a[4].keys() != b[4].keys():
            return False
        for key, value in a[4].items():  # arrays (a vector step's), numbers (a single one's)
            if isinstance(value, np.ndarray | float | int) and not np.array_equal(value, b[4][key]):
                return False
    return True


def _stepper(env, single: bool):
    """Return a step function: a single environment's resets a finished episode at once."""
    if not single:  # looked up at each call: a swapped step method takes effect
        return lambda action: env.step(action)

    def step(action):
        out = env.step(action)
        if out[2] or out[3]:
            env.reset()
        return out

    return step


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", required=True, help="an analytic id")
    parser.add_argument("--functions", required=True, help="module:qualname[,...]")
    parser.add_argument("--rev", default="HEAD", help="the git revision to compare against")
    parser.add_argument("--mode", default="SameStep", choices=["SameStep", "NextStep"])
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--rounds", type=int, default=40)
    parser.add_argument("--chunk", type=int, help="steps a chunk (default 40; 1000 single)")
    parser.add_argument("--single", action="store_true", help="single environments instead")
    args = parser.parse_args(argv)
    if args.chunk is None:
        args.chunk = 1000 if args.single else 40
    if args.chunk < 1 or args.rounds < 1:
        raise SystemExit(f"--chunk and --rounds must be positive, got {args.chunk}, {args.rounds}")
    slots = _slots(args.functions, args.rev)
    envs = []
    for _ in range(2):
        if args.single:
            env = gym.make(args.env)
        else:
            env = gym.make_vec(
                args.env,
                num_envs=args.num_envs,
                vectorization_mode="vector_entry_point",
                autoreset_mode=args.mode,
            )
        env.reset(seed=0)
        envs.append(env)
    steppers = [_stepper(env, args.single) for env in envs]
    steps = CHECKED_STEPS + args.rounds * args.chunk
    shape = (steps, *envs[0].action_space.shape)
    actions = np.random.default_rng(0).uniform(-1, 1, shape).astype(np.float32)
    outputs = []
    for side, step in enumerate(steppers):
        _use(slots, side)
        outputs.append([step(a) for a in actions[:CHECKED_STEPS]])
    print(f"same observations, rewards and info arrays over {CHECKED_STEPS} steps:", end=" ")
    print("yes" if _same(*outputs) else "NO")
    times: list[list[float]] = [[], []]
    start = CHECKED_STEPS
    for r in range(args.rounds):
        chunk = actions[start : start + args.chunk]
        for side in (0, 1) if r % 2 else (1, 0):  # each side first in every other round
            _use(slots, side)
            begin = time.process_time()
            step = steppers[side]
            for a in chunk:
                step(a)
            times[side].append((time.process_time() - begin) / len(chunk) * 1e6)
        start += args.chunk
    _use(slots, 0)
    ratios = np.array(times[1]) / np.array(times[0])
    q1, q3 = np.percentile(ratios, [25, 75])
    batch = "single" if args.single else f"x{args.num_envs} {args.mode}"
    print(
        f"{args.env} {batch}: {np.median(times[0]):.1f} us a step here, "
        f"{np.median(times[1]):.1f} us at {args.rev}; paired ratio {args.rev} / here "
        f"x{np.median(ratios):.3f} (quartiles {q1:.3f}-{q3:.3f}, {args.rounds} rounds)"
    )


if __name__ == "__main__":
    main()
