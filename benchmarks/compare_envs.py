"""Environment throughput of this tree against another checkout, measured in one run.

Runs ``benchmarks/bench_envs.py --json`` of each tree in turn, ``--rounds`` times alternately
(A, B, A, B, ...), each in a fresh process with that tree first on ``sys.path``, so both see
the same machine load; reports per environment and mode the median over the rounds of each tree
and the median of the paired ratios this tree / the other over the rounds (> 1: faster here;
a pair ran back to back, so a load that comes and goes cancels out of it). The shared machines
are noisy: read the paired ratios, not the absolute numbers.

``--focus ID`` measures one simulated id instead, by the episodes per second of *CPU* time
(``time.process_time``) of 20 seeded episodes with random actions, ``--rounds`` pairs: the CPU
time of the process is far less sensitive than the wall clock to what else the machine runs.

``--cpu`` times the analytic ids by *CPU* time instead: steps per CPU second of one
environment (three runs of 2000 steps) and env-steps per CPU second at x1024 in both autoreset
modes (three runs of 100 steps after 100), the best run of each, every round in a fresh process
per tree; the paired ratios of ``--rounds`` rounds (12 or more on these machines: a neighbour's
load still reaches a process's CPU time through the shared caches and clock).

``--instructions`` counts instructions instead (valgrind's callgrind, ``PYTHONHASHSEED=0``): each
workload (2000 single steps, 40 steps of 1024 vector environments, 3 or 2 seeded PyBullet
episodes) minus the same process without the work. Counts do not depend on the machine's load;
what is left varies by about 2 % (memory layout; three runs of one tree's 40 vector steps of
Tactile Preload: 341.1 to 346.9 million). Both trees' modules are compiled to bytecode first
(a changed module's compilation would count otherwise: ~10 % of that workload).

Run:  git worktree add /tmp/previous HEAD~1
      python benchmarks/compare_envs.py --against /tmp/previous [--rounds 3] [--json out.json]
      python benchmarks/compare_envs.py --against /tmp/previous --focus visco_gym/Regrasp-v0
      python benchmarks/compare_envs.py --against /tmp/previous --cpu --rounds 12 [--only Tactile]
      python benchmarks/compare_envs.py --against /tmp/previous --instructions [--only vector]
(``--only TEXT``: the workloads, or with ``--cpu`` the ids, whose name holds the text, e.g.
``vector`` or ``Tactile``)
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parents[1]


def _run(tree: Path, repeats: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.json"
        env = {**os.environ, "PYTHONPATH": str(tree)}
        script = tree / "benchmarks" / "bench_envs.py"
        subprocess.run(
            [sys.executable, str(script), "--json", str(out), "--repeats", str(repeats)],
            cwd=tree,
            env=env,
            check=True,
            capture_output=True,
        )
        return json.loads(out.read_text())


WORKLOAD = """
import sys, time, numpy as np, gymnasium as gym, visco_gym
kind, env_id, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
rng = np.random.default_rng(0)


def episodes(env, seeds):
    for seed in seeds:
        env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        while True:
            action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
            *_, done, cut, _ = env.step(action)
            if done or cut:
                break


if kind == "vector":
    env = gym.make_vec(env_id, num_envs=1024, vectorization_mode="vector_entry_point")
    actions = rng.uniform(-1, 1, (n, *env.action_space.shape)).astype(np.float32)
    env.reset(seed=0)
    for a in actions:
        env.step(a)
elif kind == "single":
    env = gym.make(env_id)
    actions = rng.uniform(-1, 1, (n, *env.action_space.shape)).astype(np.float32)
    env.reset(seed=0)
    for a in actions:
        *_, done, cut, _ = env.step(a)
        if done or cut:
            env.reset()
elif kind == "cpu":  # steps per CPU second, single and x1024 in both modes, best of three
    rates = {}
    for mode in ("NextStep", "SameStep"):
        env = gym.make_vec(
            env_id, num_envs=1024, vectorization_mode="vector_entry_point", autoreset_mode=mode
        )
        actions = rng.uniform(-1, 1, (4 * n, *env.action_space.shape)).astype(np.float32)
        env.reset(seed=0)
        for a in actions[:n]:
            env.step(a)
        times = []
        for part in range(1, 4):
            start = time.process_time()
            for a in actions[part * n : (part + 1) * n]:
                env.step(a)
            times.append(time.process_time() - start)
        rates[f"vector x1024 {mode} env-steps/CPU-s"] = 1024 * n / min(times)
    env = gym.make(env_id)
    actions = rng.uniform(-1, 1, (60 * n, *env.action_space.shape)).astype(np.float32)
    env.reset(seed=0)
    times = []
    for part in range(3):
        start = time.process_time()
        for a in actions[part * 20 * n : (part + 1) * 20 * n]:
            *_, done, cut, _ = env.step(a)
            if done or cut:
                env.reset()
        times.append(time.process_time() - start)
    rates["single steps/CPU-s"] = 20 * n / min(times)
    print(";".join(f"{key}={value}" for key, value in rates.items()))
else:  # "fast-forward" or "full stepping", "... cpu": print episodes per CPU second
    env = gym.make(env_id, timing={"fast_forward": kind.startswith("fast-forward")})
    episodes(env, [99])
    if kind.endswith("cpu"):
        times = []
        for _ in range(3):
            start = time.process_time()
            episodes(env, range(n))
            times.append(time.process_time() - start)
        print(n / float(np.median(times)))
    else:
        episodes(env, range(n))
"""
WORKLOADS = (
    ("single", "visco_gym/PreloadAnalytic-v0", 2000),
    ("single", "visco_gym/RegraspAnalytic-v0", 2000),
    ("vector", "visco_gym/PreloadAnalytic-v0", 40),
    ("vector", "visco_gym/RegraspAnalytic-v0", 40),
    ("single", "visco_gym/TactilePreloadAnalytic-v0", 2000),
    ("single", "visco_gym/TactileRegraspAnalytic-v0", 2000),
    ("vector", "visco_gym/TactilePreloadAnalytic-v0", 40),
    ("vector", "visco_gym/TactileRegraspAnalytic-v0", 40),
    ("fast-forward", "visco_gym/Preload-v0", 3),
    ("full stepping", "visco_gym/Preload-v0", 2),
    ("fast-forward", "visco_gym/Regrasp-v0", 3),
    ("full stepping", "visco_gym/Regrasp-v0", 2),
)


def _instructions(tree: Path, kind: str, env_id: str, n: int) -> int:
    env = {**os.environ, "PYTHONPATH": str(tree), "PYTHONHASHSEED": "0"}
    done = subprocess.run(
        [
            *("valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null"),
            *(sys.executable, "-c", WORKLOAD, kind, env_id, str(n)),
        ],
        cwd=tree,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    return int(re.search(r"Collected : (\d+)", done.stderr).group(1))


def _precompile(tree: Path) -> None:
    """Write every module's bytecode first: else the first run of a changed tree compiles it,
    and a workload's count minus the empty run's would include the compilation."""
    subprocess.run(
        [sys.executable, "-m", "compileall", "-q", str(tree / "visco_gym")],
        check=True,
        capture_output=True,
    )


def _workload_name(kind: str, env_id: str, n: int) -> str:
    return f"{env_id} {kind} x{n}"


def _count_all(other: Path, only: str | None = None) -> dict:
    for tree in (HERE, other):
        _precompile(tree)
    out = {}
    print(f"{'workload':58s} {'here':>14s} {'other':>14s} {'ratio':>7s}")
    for kind, env_id, n in WORKLOADS:
        key = _workload_name(kind, env_id, n)
        if only is not None and only not in key:
            continue
        counts = [
            _instructions(tree, kind, env_id, n) - _instructions(tree, kind, env_id, 0)
            for tree in (HERE, other)
        ]
        out[key] = {"here": counts[0], "other": counts[1], "ratio": counts[0] / counts[1]}
        print(f"{key:58s} {counts[0]:14,d} {counts[1]:14,d} {counts[0] / counts[1]:7.3f}")
    return out


def _workload_output(tree: Path, kind: str, env_id: str, n: int) -> str:
    """Run one :data:`WORKLOAD` with ``tree`` first on the path; return its last output line."""
    done = subprocess.run(
        [sys.executable, "-c", WORKLOAD, kind, env_id, str(n)],
        cwd=tree,
        env={**os.environ, "PYTHONPATH": str(tree)},
        check=True,
        capture_output=True,
        text=True,
    )
    return done.stdout.strip().splitlines()[-1]


def _focus(tree: Path, env_id: str, fast_forward: bool) -> float:
    kind = "fast-forward cpu" if fast_forward else "full stepping cpu"
    return float(_workload_output(tree, kind, env_id, 20))


ANALYTIC_IDS = (
    "visco_gym/PreloadAnalytic-v0",
    "visco_gym/RegraspAnalytic-v0",
    "visco_gym/TactilePreloadAnalytic-v0",
    "visco_gym/TactileRegraspAnalytic-v0",
)


def _cpu_rates(tree: Path, env_id: str) -> dict[str, float]:
    items = (item.split("=") for item in _workload_output(tree, "cpu", env_id, 100).split(";"))
    return {f"{env_id} {key}": float(value) for key, value in items}


def _flatten(results: dict) -> dict[str, float]:
    flat = {}
    for env_id, values in results.items():
        for key, value in values.items():
            if isinstance(value, dict):  # a PyBullet mode
                flat[f"{env_id} {key} episodes/s"] = value["episodes_per_s"]
            else:
                flat[f"{env_id} {key}"] = value
    return flat


def main(argv=None) -> dict:
    """Run the comparison; return ``{metric: {"here", "other", "ratio"}}``."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--against", type=Path, required=True, help="the other checkout")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=7, help="bench_envs.py --repeats")
    parser.add_argument("--json", help="also write the results to this file")
    parser.add_argument("--focus", help="one simulated id, timed by CPU time (see above)")
    parser.add_argument(
        "--instructions", action="store_true", help="count instructions (callgrind, see above)"
    )
    parser.add_argument("--cpu", action="store_true", help="time by CPU time (see above)")
    parser.add_argument(
        "--only", help="with --instructions or --cpu: the workloads (ids) whose name holds this"
    )
    args = parser.parse_args(argv)
    if args.only is not None and not (args.instructions or args.cpu):
        parser.error("--only selects the workloads of --instructions or the ids of --cpu")
    if args.cpu and (args.instructions or args.focus):
        parser.error("--cpu times the analytic ids: not with --instructions or --focus")
    names = ANALYTIC_IDS if args.cpu else [_workload_name(*workload) for workload in WORKLOADS]
    if args.only is not None and not any(args.only in name for name in names):
        parser.error(f"--only: no {'id' if args.cpu else 'workload'}'s name holds {args.only!r}")
    if args.instructions:  # "ratio" is here / other: < 1 means fewer instructions here
        out = _count_all(args.against.resolve(), args.only)
        if args.json:
            Path(args.json).write_text(json.dumps(out, indent=2))
        return out
    here, other = [], []
    for i in range(args.rounds):
        print(f"round {i + 1}/{args.rounds}", file=sys.stderr, flush=True)
        if args.cpu:
            ids = [i for i in ANALYTIC_IDS if args.only is None or args.only in i]
            for tree, store in ((HERE, here), (args.against.resolve(), other)):
                store.append({k: v for env_id in ids for k, v in _cpu_rates(tree, env_id).items()})
            continue
        if args.focus:
            for tree, store in ((HERE, here), (args.against.resolve(), other)):
                store.append(
                    {
                        f"{args.focus} {label} episodes/CPU-s": _focus(tree, args.focus, fast)
                        for fast, label in ((True, "fast-forward"), (False, "full stepping"))
                    }
                )
            continue
        here.append(_flatten(_run(HERE, args.repeats)))
        other.append(_flatten(_run(args.against.resolve(), args.repeats)))
    out = {}
    print(f"{'metric':58s} {'here':>12s} {'other':>12s} {'paired ratio':>13s} {'range':>13s}")
    for key in here[0]:
        if key not in other[0]:
            continue
        a = float(np.median([r[key] for r in here]))
        b = float(np.median([r[key] for r in other]))
        ratios = [x[key] / y[key] for x, y in zip(here, other, strict=True)]
        ratio = float(np.median(ratios))
        out[key] = {"here": a, "other": b, "ratio": ratio, "ratios": ratios}
        spread = f"{min(ratios):.2f}-{max(ratios):.2f}"
        print(f"{key:58s} {a:12,.1f} {b:12,.1f} {ratio:13.3f} {spread:>13s}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
