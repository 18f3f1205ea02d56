"""Wall time for PPO to reach a good policy on the Preload twin: configs compared in one run.

For each config and seed: train on one core (one torch thread), and after every policy update
(at the start of each rollout) evaluate the deterministic policy on the 200 held-out tasks of
``visco-gym evaluate`` (seeds 2,000,000 ...) against the optimum on the same tasks; the clock
is paused while evaluating, so the time is the training's alone. Reported per config: the
training time and the steps at which the gap ``(R_opt - R) / |R_opt|`` first reaches
``--target`` (5 %), the median over the seeds, and the ratio of each config's median to the
first config's. Runs alternate config by config within each seed (the machine's drift
shared).

Run:  python benchmarks/bench_time_to_policy.py [--configs A.yaml B.yaml] [--seeds 0 1 2]
      [--target 0.05] [--json out.json]

The first config is the reference: by default the PPO Preload config as it was before 0.13
(``benchmarks/configs/ppo_preload_0.12.yaml``, 8 single environments in SB3's ``DummyVecEnv``)
against today's default ``configs/agents/ppo_preload.yaml``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = [
    ROOT / "benchmarks" / "configs" / "ppo_preload_0.12.yaml",
    ROOT / "configs" / "agents" / "ppo_preload.yaml",
]


_OPTIMUM: dict = {}  # the optimum's mean return per (environment, config, tasks)


def time_to_target(path: Path, seed: int, target: float, tasks: int) -> dict:
    """Train one seed of a config until its gap reaches ``target``; when, and the curve."""
    from stable_baselines3.common.callbacks import BaseCallback

    from agents import config as agent_config
    from agents.evaluate import EVALUATION_SEED
    from agents.policies import LearnedPolicy
    from agents.train import train
    from visco_gym.evaluation import play
    from visco_gym.policies import OptimalPolicy

    cfg = agent_config.load(path)
    seeds = range(EVALUATION_SEED, EVALUATION_SEED + tasks)
    env = gym.make(cfg["env"], **cfg["env_config"])
    key = json.dumps([cfg["env"], cfg["env_config"], tasks])
    if key not in _OPTIMUM:
        _OPTIMUM[key] = float(np.mean([e["return"] for e in play(env, OptimalPolicy(), seeds)]))
    optimum = _OPTIMUM[key]
    curve: list[dict] = []

    class Gap(BaseCallback):
        """After each update (a rollout's start): the gap on the held-out tasks, clock paused."""

        def _on_training_start(self) -> None:
            self.paused, self.start, self.reached = 0.0, time.perf_counter(), False

        def _on_step(self) -> bool:
            return not self.reached  # stop training at the target

        def _on_rollout_start(self) -> None:
            if self.model.num_timesteps == 0 or self.reached:
                return
            stop = time.perf_counter()
            policy = LearnedPolicy(self.model, self.model.get_vec_normalize_env())
            mean = float(np.mean([e["return"] for e in play(env, policy, seeds)]))
            gap = (optimum - mean) / abs(optimum)
            curve.append(
                {
                    "timesteps": int(self.model.num_timesteps),
                    "train_s": stop - self.start - self.paused,
                    "gap": gap,
                }
            )
            self.paused += time.perf_counter() - stop
            self.reached = gap <= target

    with tempfile.TemporaryDirectory() as folder:
        train(cfg, folder, seed, progress_bar=False, extra_callbacks=[Gap()])
    env.close()
    reached = next((point for point in curve if point["gap"] <= target), None)
    return {
        "config": str(path.relative_to(ROOT)),
        "seed": seed,
        "reached": reached is not None,
        "train_s": reached["train_s"] if reached else None,
        "timesteps": reached["timesteps"] if reached else None,
        "curve": curve,
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--configs", nargs="+", type=Path, default=CONFIGS)
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--target", type=float, default=0.05, help="the gap to reach")
    parser.add_argument("--tasks", type=int, default=200, help="held-out tasks")
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    runs = []
    for seed in args.seeds:
        for path in args.configs:
            path = path.resolve()
            runs.append(time_to_target(path, seed, args.target, args.tasks))
            run = runs[-1]
            print(
                f"  {run['config']} seed {seed}: "
                + (
                    f"gap <= {args.target:.0%} at {run['timesteps']} steps, {run['train_s']:.1f} s"
                    if run["reached"]
                    else "target not reached"
                ),
                file=sys.stderr,
            )
    summary = {}
    for path in args.configs:
        name = str(path.resolve().relative_to(ROOT))
        mine = [r for r in runs if r["config"] == name]
        times = [r["train_s"] for r in mine if r["reached"]]
        summary[name] = {
            "median_train_s": statistics.median(times) if len(times) == len(mine) else None,
            "median_timesteps": statistics.median(r["timesteps"] for r in mine)
            if len(times) == len(mine)
            else None,
            "train_s": [r["train_s"] for r in mine],
            "timesteps": [r["timesteps"] for r in mine],
        }
    reference = summary[str(args.configs[0].resolve().relative_to(ROOT))]["median_train_s"]
    for name, row in summary.items():
        ratio = row["median_train_s"] / reference if reference and row["median_train_s"] else None
        row["ratio_to_first"] = ratio
        shown = f"{row['median_train_s']:.1f} s" if row["median_train_s"] else "not reached"
        print(
            f"{name}: median {shown} to gap <= {args.target:.0%} over seeds {args.seeds} "
            f"(steps {row['timesteps']}, times {[round(t or 0, 1) for t in row['train_s']]})"
            + (f", x{ratio:.2f} of the first" if ratio else "")
        )
    figures = {"target": args.target, "seeds": args.seeds, "summary": summary, "runs": runs}
    if args.json:
        args.json.write_text(json.dumps(figures, indent=1))
    return figures


if __name__ == "__main__":
    main()
