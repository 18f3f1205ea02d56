"""The learning results of docs/results.md: train each agent config for its seeds, evaluate.

For every config and seed: ``visco-gym train --config CONFIG --seed S`` (skipped when the run
is already complete), then the evaluation on held-out seeded tasks (200 for Preload, 500 for
Regrasp, whose returns are noisier) against the heuristics and the analytic optimum, in the
config's environment and, for the default Preload agent, also in ``visco_gym/Preload-v0``
(PyBullet). Writes ``docs/results.md`` (the table, with the command of
each row) and the learning curves ``docs/results/<config>.png``; prints the table.

Run:  python benchmarks/results.py [--out runs/results] [--configs ...]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from agents import config as agent_config
from agents.evaluate import evaluate
from agents.train import METRICS, run_folder, train
from visco_gym.registration import spec_of

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ["ppo_preload", "sac_preload", "td3_preload", "ppo_regrasp", "ppo_regrasp_expected"]


def _curves(name: str, runs: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.4))
    for seed, metrics in runs.items():
        curve = metrics["evaluations"]
        ax.plot(
            [c["timesteps"] for c in curve],
            [c["mean_reward"] for c in curve],
            marker="o",
            ms=3,
            label=f"seed {seed}",
        )
    ax.set_xlabel("timesteps")
    ax.set_ylabel("evaluation return (mean)")
    ax.set_title(name)
    ax.legend(fontsize=7)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="runs/results")
    parser.add_argument(
        "--episodes",
        type=int,
        help="held-out tasks per evaluation (default: the task record's, 200 Preload, 500 Regrasp)",
    )
    parser.add_argument("--seeds", nargs="+", type=int, help="only these seeds of each config")
    parser.add_argument(
        "--render-only", action="store_true", help="rewrite docs/results.md from results.json"
    )
    parser.add_argument(
        "--pybullet",
        nargs="*",
        default=["ppo_preload"],
        help="configs also evaluated in the PyBullet environment",
    )
    parser.add_argument("--configs", nargs="+", default=CONFIGS)
    args = parser.parse_args(argv)
    if args.render_only:  # the table from results.json, the curves from the runs' metrics
        for name in args.configs:
            runs = {
                int(path.parent.name.split("_")[1]): json.loads(path.read_text())
                for path in sorted((Path(args.out) / name).glob(f"seed_*/{METRICS}"))
            }
            if runs:
                _curves(name, runs, ROOT / "docs" / "results" / f"{name}.png")
        _write([], args)
        return []
    rows = []
    for name in args.configs:
        path = ROOT / "configs" / "agents" / f"{name}.yaml"
        cfg = agent_config.load(path)
        out = Path(args.out) / name
        runs = {}
        for seed in cfg["seeds"] if args.seeds is None else args.seeds:
            run = run_folder(out, seed)
            if (run / METRICS).is_file():
                metrics = json.loads((run / METRICS).read_text())
            else:
                metrics = train(cfg, out, seed, progress_bar=False, overwrite=True)
            runs[seed] = metrics
            spec = spec_of(cfg["env"])
            envs = [cfg["env"]]
            if name in args.pybullet and spec.simulated_id is not None:
                envs.append(spec.simulated_id)
            for env_id in envs:
                start = time.perf_counter()
                episodes = args.episodes or spec.evaluation_episodes
                report = evaluate(run, env_id, episodes)
                reference = spec.best_heuristic  # the heuristic to beat
                margin = report["learned_minus"][reference]
                learned = report["summary"]["learned"]
                rows.append(
                    {
                        "config": name,
                        "env": env_id,
                        "seed": seed,
                        "return": learned["mean_return"],
                        "ci95": learned["ci95"],
                        "optimum": report["summary"]["optimum"]["mean_return"],
                        "gap": learned["gap"],
                        "reference": reference,
                        "margin": margin["mean"],
                        "margin_ci95": margin["ci95"],
                        "train_s": metrics["wall_time_s"],
                        "timesteps": metrics["timesteps"],
                        "evaluation_s": time.perf_counter() - start,
                        "episodes": episodes,
                        "command": f"visco-gym train --config configs/agents/{name}.yaml "
                        f"--seed {seed} --out {out} && visco-gym evaluate --run {run} "
                        f"--env {env_id} --episodes {episodes}",
                    }
                )
                print(json.dumps({k: v for k, v in rows[-1].items() if k != "command"}))
        _curves(name, runs, ROOT / "docs" / "results" / f"{name}.png")
    _write(rows, args)
    return rows


def _write(rows: list[dict], args) -> None:
    # Rows of earlier runs of this script (other configs) are kept; a row redone replaces its
    # old self.
    store = ROOT / "docs" / "results" / "results.json"
    old = json.loads(store.read_text()) if store.is_file() else []
    key = lambda r: (r["config"], r["env"], r["seed"])  # noqa: E731
    redone = {key(r) for r in rows}
    rows = [r for r in old if key(r) not in redone] + rows
    rows.sort(
        key=lambda r: (
            CONFIGS.index(r["config"]) if r["config"] in CONFIGS else 99,
            r["env"],
            r["seed"],
        )
    )
    store.parent.mkdir(parents=True, exist_ok=True)
    store.write_text(json.dumps(rows, indent=1))
    lines = [
        "# Learning results",
        "",
        "Every row: one training seed of one agent config (`configs/agents/`), evaluated on "
        "the held-out seeded tasks of its row (seeds 2000000 on), the same tasks for the "
        "learned policy, the heuristics and the analytic optimum executed in that environment. "
        "Gap = (R_opt - R) / |R_opt|. Margin: the learned return minus the best heuristic's "
        "(greedy for Preload, the best never-regrasp policy for Regrasp), paired over the tasks, "
        "with its 95 % confidence interval. Training time: wall clock on one core of the 2-core "
        "machine. Produced by `python benchmarks/results.py`.",
        "",
        "| config | environment | seed | tasks | return (95 % CI) | optimum | gap | margin over | "
        "margin (95 % CI) | timesteps | training time |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['config']} | `{r['env'].split('/')[1]}` | {r['seed']} | "
            f"{r.get('episodes', spec_of(r['env']).evaluation_episodes)} | "
            f"{r['return']:.4f} +- {r['ci95']:.4f} | {r['optimum']:.4f} | "
            f"{100 * r['gap']:.1f} % | {r['reference']} | {r['margin']:+.4f} +- "
            f"{r['margin_ci95']:.4f} | {r['timesteps']:,} | {r['train_s']:.0f} s |"
        )
    lines += ["", "Commands of the rows:", ""]
    for r in rows:
        lines.append(f"- `{r['command']}`")
    lines += ["", "## Learning curves", ""]
    for name in dict.fromkeys(r["config"] for r in rows):
        lines.append(f"![{name}](results/{name}.png)")
    lines.append("")
    (ROOT / "docs" / "results.md").write_text("\n".join(lines))
    summary = {
        "gaps": {f"{r['config']}/{r['env']}/{r['seed']}": r["gap"] for r in rows},
        "median_gap": float(np.median([r["gap"] for r in rows])),
    }
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
