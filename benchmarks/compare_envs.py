"""Environment throughput of this tree against another checkout, measured in one run.

Runs ``benchmarks/bench_envs.py --json`` of each tree in turn, ``--rounds`` times alternately
(A, B, A, B, ...), each in a fresh process with that tree first on ``sys.path``, so both see
the same machine load; reports per environment and mode the median over the rounds and the ratio
this tree / the other (> 1: faster here). The shared machines are noisy: read the ratios, not
the absolute numbers.

Run:  git worktree add /tmp/previous HEAD~1
      python benchmarks/compare_envs.py --against /tmp/previous [--rounds 3] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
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
    args = parser.parse_args(argv)
    here, other = [], []
    for i in range(args.rounds):
        print(f"round {i + 1}/{args.rounds}", file=sys.stderr, flush=True)
        here.append(_flatten(_run(HERE, args.repeats)))
        other.append(_flatten(_run(args.against.resolve(), args.repeats)))
    out = {}
    print(f"{'metric':62s} {'here':>12s} {'other':>12s} {'ratio':>7s}")
    for key in here[0]:
        if key not in other[0]:
            continue
        a = float(np.median([r[key] for r in here]))
        b = float(np.median([r[key] for r in other]))
        out[key] = {"here": a, "other": b, "ratio": a / b}
        print(f"{key:62s} {a:12,.1f} {b:12,.1f} {a / b:7.3f}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
