"""The decision figures of the tactile tasks (issue 13) over 500 seeded default tasks.

For each tactile id: the references (clairvoyant, blind, estimate-then-act) and the heuristics
at the default sensor and at zero noise (``ideal_sensor``), and a sweep of estimate-then-act
as the sensor noise grows from zero (the noise and the quantum of every reading times a
factor), against the clairvoyant and blind returns of the same tasks. Writes a JSON of the
summaries and the plot ``docs/figures/<task>_noise.png``.

Run:  python benchmarks/tactile_references.py [--episodes 500] [--sweep-episodes 100]
      [--workers 2] [--env ID ...] [--json benchmarks/results/tactile_references.json]
(an existing JSON keeps the results of the ids not run)
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import visco_gym  # noqa: E402
from visco_gym.evaluation import (  # noqa: E402
    REFERENCE_SEED,
    mean_ci,
    references_table,
    summarize_references,
)
from visco_gym.registration import TASKS  # noqa: E402
from visco_gym.tasks.tactile import QUANTITIES, ideal_sensor  # noqa: E402

FACTORS = (0.0, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0)
GOALS = {"value_of_touch": 0.15, "below_clairvoyant": 0.10, "recovered": 0.50, "ideal": 0.90}


def scaled_sensor(env_id: str, factor: float) -> dict:
    """Config overrides: every reading's noise and quantum times ``factor`` (0: ideal)."""
    if factor == 0:
        return ideal_sensor()
    import gymnasium as gym

    sensor = gym.make(env_id).unwrapped.task.config["sensor"]
    return {
        f"sensor.{q}.{k}": sensor[q][k] * factor
        for q in QUANTITIES
        for k in ("noise", "resolution")
    }


def _play_all(job) -> dict:
    """Play every run of the benchmark on one chunk of seeds, in one worker.

    One process plays a task under every sensor in turn, so the prior analysis of the task
    (the blind plan, the adaptive pose: the costly part, the same for every sensor) is computed
    once and found in the cache after.
    """
    from visco_gym.evaluation import _play_chunk

    env_id, seeds, runs = job
    return {label: _play_chunk((env_id, config, seeds, names)) for label, config, names in runs}


def run(env_id: str, episodes: int, sweep: int, workers: int, seed: int) -> dict:
    from concurrent.futures import ProcessPoolExecutor

    seeds = list(range(seed, seed + episodes))
    runs = [("default", {}, None), ("ideal", ideal_sensor(), None)]
    sweep_runs = [(f"x{f:g}", scaled_sensor(env_id, f), ["estimate_then_act"]) for f in FACTORS]
    size = 10
    jobs = []
    for i in range(0, episodes, size):
        chunk = seeds[i : i + size]
        extra = sweep_runs if i < sweep else []
        jobs.append((env_id, chunk, runs + [(lb, cf, nm) for lb, cf, nm in extra]))
    start = time.perf_counter()
    parts = []
    with ProcessPoolExecutor(workers) as pool:
        for part in pool.map(_play_all, jobs):
            parts.append(part)
            done = sum(len(p["default"]["clairvoyant"]) for p in parts)
            print(f"\r  {done}/{episodes} tasks", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    elapsed = time.perf_counter() - start

    def gather(label):
        names = next(p[label] for p in parts if label in p).keys()
        return {n: [e for p in parts if label in p for e in p[label][n]] for n in names}

    out = {}
    for label in ("default", "ideal"):
        summary = summarize_references(env_id, gather(label), seed)
        out[label] = summary
        print(f"{label} sensor\n" + references_table(summary))
    out["wall_time_s"] = elapsed
    base = out["default"]["episodes_detail"]
    # the expected return where the task reports it: the outcome's draw averaged out
    key = "expected_return" if "expected" in out["default"] else "return"
    clair = np.array([e[key] for e in base["clairvoyant"][:sweep]])
    blind = np.array([e[key] for e in base["blind"][:sweep]])
    rows = []
    for factor, (label, _, _) in zip(FACTORS, sweep_runs, strict=True):
        if not sweep:  # --sweep-episodes 0: no sweep
            break
        returns = np.array([e[key] for e in gather(label)["estimate_then_act"]])
        recovered, half = mean_ci((returns - blind) / (clair.mean() - blind.mean()))
        rows.append(
            {
                "factor": factor,
                "mean_return": float(returns.mean()),
                "recovered": recovered,
                "recovered_ci95": half,
            }
        )
        print(
            f"noise x{factor:g}: estimate-then-act {returns.mean():.4f}, "
            f"recovers {100 * recovered:.1f} % (±{100 * half:.1f}) of the value of touch"
        )
    out["sweep"] = {
        "episodes": sweep,
        "score": key,
        "clairvoyant": float(clair.mean()),
        "blind": float(blind.mean()),
        "rows": rows,
    }
    return out


def plot(env_id: str, result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result["sweep"]["rows"]
    factors = np.array([r["factor"] for r in rows])
    x = np.where(factors == 0, 0.3, factors)  # zero noise drawn left of the log axis
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    ax.errorbar(
        x,
        [100 * r["recovered"] for r in rows],
        yerr=[100 * r["recovered_ci95"] for r in rows],
        marker="o",
        capsize=3,
        label="estimate-then-act",
    )
    ax.axhline(100, color="C2", lw=1, ls="--", label="clairvoyant (100 %)")
    ax.axhline(0, color="C3", lw=1, ls="--", label="blind (0 %)")
    ax.set_xscale("log")
    ax.set_xticks(x, ["0"] + [f"x{f:g}" for f in factors[1:]])
    ax.set_xlabel("sensor noise and quantum (x the default)")
    ax.set_ylabel("value of touch recovered [%]")
    score = "expected returns" if result["sweep"]["score"] == "expected_return" else "returns"
    title = f"{env_id.split('/')[-1]}: {result['sweep']['episodes']} seeded tasks, {score}"
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _commit() -> str:
    """The checkout's commit (and ``+changes`` when the tree differs from it), or ``unknown``."""
    import subprocess

    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain"], capture_output=True, text=True)
        return head + ("+changes" if dirty.stdout.strip() else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--sweep-episodes", type=int, default=100, help="a multiple of 10")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=REFERENCE_SEED)
    parser.add_argument("--env", action="append", help="ids (default: every tactile id)")
    parser.add_argument(
        "--json", type=Path, default=Path("benchmarks/results/tactile_references.json")
    )
    parser.add_argument("--figures", type=Path, default=Path("docs/figures"))
    args = parser.parse_args()
    tactile = [s.analytic_id for s in TASKS.values() if s.references is not None]
    ids = args.env or tactile
    unknown = [i for i in ids if i not in tactile]
    if unknown:
        parser.error(f"--env {unknown[0]!r} has no references; choose among {tactile}")
    args.figures.mkdir(parents=True, exist_ok=True)  # before the run, not after its hours
    report = {}
    if args.json.exists():  # keep the ids not run this time
        report = json.loads(args.json.read_text())
    report.update({"visco_gym": visco_gym.__version__, "goals": GOALS})
    commit = _commit()  # before the run writes its figures into the tree
    for env_id in ids:
        result = run(env_id, args.episodes, args.sweep_episodes, args.workers, args.seed)
        name = TASKS[next(n for n, s in TASKS.items() if env_id in s.env_ids)].name
        if result["sweep"]["rows"]:
            plot(env_id, result, args.figures / f"{name}_noise.png")
        for label in ("default", "ideal"):
            result[label].pop("episodes_detail")
        result["visco_gym"] = visco_gym.__version__
        result["commit"] = commit
        report[env_id] = result
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(report, indent=1))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
