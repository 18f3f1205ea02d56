"""Training throughput on one core: SB3's DummyVecEnv of single environments against the
task's native vector environment (``vec_env: native``, agents/vec_env.py), same config.

Both train bit for bit alike (the same float32 observations and rewards,
tests/agents/test_native_vec_env.py), so the ratio is what the
stepping costs. For each config: ``--timesteps`` steps of ``model.learn`` (no evaluation, no
checkpoint), one torch thread, the median of ``--repeats`` runs of each, alternated.

Run:  python benchmarks/bench_training.py [--config configs/agents/ppo_preload.yaml ...]
      [--timesteps 40000] [--repeats 3] [--n-envs N] [--json out.json]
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
import torch  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents, from a clone
from agents import config as agent_config  # noqa: E402
from agents.train import _model, make_vec_env  # noqa: E402

CONFIGS = ["configs/agents/ppo_preload.yaml", "configs/agents/ppo_regrasp.yaml"]


def train_seconds(cfg: dict, kind: str, timesteps: int) -> float:
    """Wall time (s) of ``timesteps`` steps of learning with the vector env ``kind``."""
    cfg = {**cfg, "vec_env": kind}
    torch.manual_seed(0)
    model = _model(cfg, make_vec_env(cfg, 0), 0, None)
    start = time.perf_counter()
    model.learn(timesteps)
    return time.perf_counter() - start


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--config", action="append", help="agent configs (default: PPO's)")
    parser.add_argument("--timesteps", type=int, default=40_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--n-envs", type=int, help="override the configs' n_envs")
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    results = {}
    for path in args.config or CONFIGS:
        overrides = {} if args.n_envs is None else {"n_envs": args.n_envs}
        cfg = agent_config.load(path, **overrides)
        times = {"dummy": [], "native": []}
        for _ in range(args.repeats):
            for kind in times:
                times[kind].append(train_seconds(cfg, kind, args.timesteps))
        dummy, native = (float(np.median(times[k])) for k in ("dummy", "native"))
        results[path] = {
            "n_envs": cfg["n_envs"],
            "dummy_steps_per_s": args.timesteps / dummy,
            "native_steps_per_s": args.timesteps / native,
            "speedup": dummy / native,
        }
        print(
            f"{path} (n_envs {cfg['n_envs']}): dummy {args.timesteps / dummy:,.0f} steps/s, "
            f"native {args.timesteps / native:,.0f} steps/s, x{dummy / native:.2f}"
        )
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return results


if __name__ == "__main__":
    main()
