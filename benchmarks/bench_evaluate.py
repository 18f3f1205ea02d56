"""Wall time of `visco-gym evaluate` serial against `--workers N` (Ray), the same report.

Trains a short PPO run on the Preload twin whose env config steps every hold at 1 kHz
(``timing.fast_forward: false``), then evaluates it in ``visco_gym/Preload-v0`` on the same
held-out tasks with one worker and with ``--workers N``: each evaluation a fresh
``visco-gym evaluate`` process, so the parallel one's time includes Ray's start-up and its
workers' imports. Checks that the reports (JSON with every episode, Markdown) are byte for
byte the same, and prints the medians and their ratio (runs alternate: serial, parallel).

Run:  python benchmarks/bench_evaluate.py [--episodes 200] [--workers 2] [--repeats 1]
      [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _train(folder: Path) -> Path:
    from agents import config as agent_config
    from agents.train import run_folder, train

    cfg = agent_config.load(
        ROOT / "configs" / "agents" / "ppo_preload.yaml",
        timesteps=4096,
        env_config={"timing": {"fast_forward": False}},
    )
    train(cfg, folder, 0, progress_bar=False, overwrite=True)
    return run_folder(folder, 0)


def _evaluate(run: Path, env_id: str, episodes: int, workers: int, out: Path) -> float:
    command = [sys.executable, "-m", "visco_gym.cli", "evaluate", "--run", str(run)]
    command += ["--env", env_id, "--episodes", str(episodes), "--workers", str(workers)]
    command += ["--out", str(out)]
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    return time.perf_counter() - start


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--env", default="visco_gym/Preload-v0")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args(argv)
    times: dict = {1: [], args.workers: []}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        run = _train(folder / "run")
        reports = {}
        for repeat in range(args.repeats):
            for workers in times:
                out = folder / f"report_{workers}_{repeat}"
                times[workers].append(_evaluate(run, args.env, args.episodes, workers, out))
                reports.setdefault(workers, [])
                reports[workers].append(
                    [(out / name).read_bytes() for name in ("report.json", "report.md")]
                )
                print(f"  workers {workers}: {times[workers][-1]:.1f} s", file=sys.stderr)
        same = all(r == reports[1][0] for rs in reports.values() for r in rs)
    serial, parallel = (statistics.median(times[w]) for w in times)
    figures = {
        "env": args.env,
        "episodes": args.episodes,
        "workers": args.workers,
        "serial_s": serial,
        "parallel_s": parallel,
        "speedup": serial / parallel,
        "same_report": same,
        "runs": {str(w): t for w, t in times.items()},
    }
    print(
        f"{args.env}, {args.episodes} tasks: serial {serial:.1f} s, --workers {args.workers} "
        f"{parallel:.1f} s (Ray's start-up included): x{serial / parallel:.2f}; reports "
        f"{'identical' if same else 'DIFFER'}"
    )
    if args.json:
        args.json.write_text(json.dumps(figures, indent=1))
    if not same:
        raise SystemExit("the parallel report differs from the serial one")
    return figures


if __name__ == "__main__":
    main()
