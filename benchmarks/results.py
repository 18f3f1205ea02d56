"""The learning results of docs/results.md: train each agent config for its seeds, evaluate.

For every config and seed: ``visco-gym train --config CONFIG --seed S`` (skipped when the run
is already complete), then the evaluation on held-out seeded tasks (200 for Preload, 500 for
Regrasp and the tactile tasks, whose returns are noisier) against the heuristics and the
analytic optimum, in the config's environment and, for the default Preload agent, also in
``visco_gym/Preload-v0`` (PyBullet). The baselines of one environment play once and serve
every seed (they do not depend on the learned policy). For the tactile tasks a row also gives
the fraction of the value of touch recovered and the margins over the blind optimum, every
heuristic and estimate-then-act, each with its paired 95 % CI.

Writes ``docs/results.md`` (the tables, with the command of each row) and the learning curves
``docs/results/<config>.png``: the evaluation return of every seed, their mean and range, and
as reference lines the optimum (the clairvoyant for a tactile task), the blind optimum and the
best heuristic on the same evaluation tasks (cached in ``docs/results/reference_lines.json``).

``--workers N``: the runs still to train are trained N at a time (each a worker of one CPU
and one torch thread: Ray's if installed, on the cluster at ``--address`` if given, else local
processes; :func:`visco_gym.parallel.map_jobs`), then every evaluation shares its tasks over
the N workers. Rows do not depend on N: each run is seeded and trains alone on its worker
(its wall time is its own, with the others training beside it).

Run:  python benchmarks/results.py [--out runs/results] [--configs ...] [--workers N]
      [--address ADDR] [--pybullet CONFIG ...] [--only-pybullet]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from agents import config as agent_config
from agents.evaluate import EVALUATION_SEED, evaluate, play_baselines
from agents.train import METRICS, run_folder, train, train_job
from visco_gym.parallel import map_jobs
from visco_gym.registration import spec_of

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = [
    "ppo_preload",
    "sac_preload",
    "td3_preload",
    "ppo_regrasp",
    "ppo_regrasp_expected",
    "ppo_tactile_preload",
    "recurrent_ppo_tactile_preload",
    "ppo_tactile_regrasp",
    "recurrent_ppo_tactile_regrasp",
    "td3_tactile_regrasp",
    "dagger_tactile_regrasp",
]
LINES = ROOT / "docs" / "results" / "reference_lines.json"


def reference_lines(cfg: dict) -> dict:
    """Mean returns of the optimum (the clairvoyant of a tactile task), the blind optimum and
    the best heuristic on the config's training-evaluation tasks (what its learning curve is
    measured on). Every heuristic plays; the best on these tasks is the line. Cached per
    policy in docs/results/reference_lines.json."""
    import gymnasium as gym

    spec = spec_of(cfg["env"])
    evaluation = cfg["evaluation"]
    # the tasks of the training evaluation: one environment seeded once, its episodes 0, 1, ...
    key = json.dumps(
        [cfg["env"], cfg["env_config"], "sequence", evaluation["seed"], evaluation["episodes"]]
    )
    cache = json.loads(LINES.read_text()) if LINES.is_file() else {}
    means = cache.setdefault(key, {})
    env = gym.make(cfg["env"], **cfg["env_config"])
    heuristics = [p.name for p in spec.part("baselines")(env.unwrapped.task, 0)]
    env.close()
    wanted = ["optimum", *heuristics] + (["blind"] if spec.references else [])
    missing = [name for name in wanted if name not in means]
    if missing:
        seeds = range(evaluation["seed"], evaluation["seed"] + evaluation["episodes"])
        played = play_baselines(
            cfg["env"], cfg["env_config"], seeds, names=missing, sequential=True
        )
        means.update(
            {name: float(np.mean([e["return"] for e in eps])) for name, eps in played.items()}
        )
        LINES.parent.mkdir(parents=True, exist_ok=True)
        LINES.write_text(json.dumps(cache, indent=1))
    best = max(heuristics, key=lambda name: means[name])
    return {name: means[name] for name in ("optimum", "blind", best) if name in means}


def _curves(name: str, runs: dict, out: Path, lines: dict | None = None, spec=None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    curves = {
        seed: (
            [c["timesteps"] for c in m["evaluations"]],
            [c["mean_reward"] for c in m["evaluations"]],
        )
        for seed, m in runs.items()
        if m["evaluations"]
    }
    for seed, (steps, values) in curves.items():
        ax.plot(steps, values, lw=0.8, alpha=0.6, marker="o", ms=2, label=f"seed {seed}")
    if len(curves) > 1:  # the spread over seeds at the evaluations they share
        length = min(len(v) for _, v in curves.values())
        steps = next(iter(curves.values()))[0][:length]
        stack = np.array([v[:length] for _, v in curves.values()])
        ax.fill_between(steps, stack.min(0), stack.max(0), color="#4c72b0", alpha=0.15, lw=0)
        ax.plot(steps, stack.mean(0), color="#4c72b0", lw=2, label=f"mean of {len(curves)} seeds")
    styles = {"optimum": ("k", "--"), "blind": ("#c44e52", ":")}
    for ref, value in (lines or {}).items():
        colour, dash = styles.get(ref, ("#55a868", "-."))
        label = "clairvoyant" if ref == "optimum" and spec is not None and spec.references else ref
        label = label if ref in styles else f"best heuristic ({ref})"
        ax.axhline(value, color=colour, ls=dash, lw=1.2, label=f"{label} {value:.3f}")
    ax.set_xlabel("timesteps")
    ax.set_ylabel("evaluation return (mean)")
    ax.set_title(name)
    ax.legend(fontsize=6, loc="lower right")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def _baselines(
    out: Path, env_id: str, cfg: dict, episodes: int, workers: int, address=None
) -> dict:
    """The baselines' episodes on an environment's evaluation tasks, played once per code.

    Kept in ``OUT/baselines/`` under a digest of the environment, its config, the tasks and the
    code (the package version and the git commit), so that rows of one environment evaluated
    by separate runs of this script share one play; another commit plays them again.
    """
    import hashlib
    import subprocess

    import visco_gym

    commit = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    key = json.dumps(
        [env_id, cfg["env_config"], EVALUATION_SEED, episodes, visco_gym.__version__, commit]
    )
    path = out / "baselines" / f"{hashlib.sha256(key.encode()).hexdigest()[:16]}.json"
    if path.is_file():
        return json.loads(path.read_text())["episodes"]
    seeds = range(EVALUATION_SEED, EVALUATION_SEED + episodes)
    played = play_baselines(env_id, cfg["env_config"], seeds, workers=workers, address=address)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"key": json.loads(key), "episodes": played}))
    return played


def _config_curves(name: str, cfg: dict, runs: dict) -> None:
    """Draw a config's learning curves with its reference lines (docs/results/NAME.png)."""
    lines = reference_lines(cfg)
    _curves(name, runs, ROOT / "docs" / "results" / f"{name}.png", lines, spec_of(cfg["env"]))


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
    parser.add_argument(
        "--only-pybullet",
        action="store_true",
        help="evaluate the --pybullet configs in their PyBullet environment only (the rows of "
        "their own environment kept from results.json)",
    )
    parser.add_argument("--configs", nargs="+", default=CONFIGS)
    parser.add_argument(
        "--workers",
        type=int,
        default=1,
        help="runs trained at once, and workers sharing each evaluation's tasks",
    )
    parser.add_argument("--address", help="a Ray cluster's address (default: embedded Ray)")
    args = parser.parse_args(argv)
    if args.render_only:  # the table from results.json, the curves from the runs' metrics
        for name in args.configs:
            runs = {
                int(path.parent.name.split("_")[1]): json.loads(path.read_text())
                for path in sorted((Path(args.out) / name).glob(f"seed_*/{METRICS}"))
            }
            if runs:
                cfg = agent_config.load(ROOT / "configs" / "agents" / f"{name}.yaml")
                _config_curves(name, cfg, runs)
        _write([], args)
        return []
    if args.workers > 1 or args.address:  # the runs still to train, in parallel first
        jobs = []
        for name in args.configs:
            cfg = agent_config.load(ROOT / "configs" / "agents" / f"{name}.yaml")
            for seed in cfg["seeds"] if args.seeds is None else args.seeds:
                if not (run_folder(Path(args.out) / name, seed) / METRICS).is_file():
                    jobs.append((cfg, Path(args.out).resolve() / name, seed))
        map_jobs(train_job, jobs, args.workers, args.address)
    rows = []
    shared = {}  # the baselines of one environment's evaluation tasks, for every seed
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
                envs = [spec.simulated_id] if args.only_pybullet else [*envs, spec.simulated_id]
            for env_id in envs:
                start = time.perf_counter()
                episodes = args.episodes or spec.evaluation_episodes
                key = json.dumps([env_id, cfg["env_config"], episodes])
                if key not in shared:
                    shared[key] = _baselines(
                        Path(args.out), env_id, cfg, episodes, args.workers, args.address
                    )
                report = evaluate(
                    run,
                    env_id,
                    episodes,
                    baseline_results=shared[key],
                    workers=args.workers,
                    address=args.address,
                )
                reference = spec.best_heuristic  # the heuristic to beat
                margin = report["learned_minus"][reference]
                learned = report["summary"]["learned"]
                tactile = {}
                if "touch_recovered" in report:
                    tactile = {
                        "touch": report["touch_recovered"],
                        "clairvoyant": report["summary"]["optimum"]["mean_return"],
                        "blind": report["summary"]["blind"]["mean_return"],
                        "margins": report["learned_minus"],
                    }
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
                        **tactile,
                    }
                )
                print(json.dumps({k: v for k, v in rows[-1].items() if k != "command"}))
        _config_curves(name, cfg, runs)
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
        "with its 95 % confidence interval. Training time: the run's wall clock on the 2-core "
        "machine, one run per core (the three dagger_tactile_regrasp seeds shared the two "
        "cores, about 2/3 of one each). Produced by `python benchmarks/results.py`.",
        "",
        "| config | environment | seed | tasks | return (95 % CI) | optimum | gap | margin over | "
        "margin (95 % CI) | timesteps | training time |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    plain = [r for r in rows if "touch" not in r]
    tactile = [r for r in rows if "touch" in r]
    for r in plain:
        lines.append(
            f"| {r['config']} | `{r['env'].split('/')[1]}` | {r['seed']} | "
            f"{r.get('episodes', spec_of(r['env']).evaluation_episodes)} | "
            f"{r['return']:.4f} +- {r['ci95']:.4f} | {r['optimum']:.4f} | "
            f"{100 * r['gap']:.1f} % | {r['reference']} | {r['margin']:+.4f} +- "
            f"{r['margin_ci95']:.4f} | {r['timesteps']:,} | {r['train_s']:.0f} s |"
        )
    if tactile:
        lines += [
            "",
            "## Tactile tasks",
            "",
            "The value of touch recovered, (R - R_blind) / (R_clairvoyant - R_blind), with its "
            "paired-bootstrap 95 % CI (realized returns; in brackets the expected returns, the "
            "outcome's draw averaged out); the learned return minus the blind optimum's, the "
            "best heuristic's and estimate-then-act's, paired over the tasks, with 95 % CIs.",
            "",
            "| config | environment | seed | tasks | return (95 % CI) | clairvoyant | blind | "
            "touch recovered (95 % CI) | minus blind | minus best heuristic | "
            "minus estimate-then-act | timesteps | training time |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in tactile:
            t, m = r["touch"]["return"], r["margins"]
            expected = r["touch"].get("expected")
            bracket = f" [{100 * expected['fraction']:.1f} %]" if expected else ""
            heuristics = [n for n in m if n not in ("random", "optimum", "blind")]
            heuristics = [n for n in heuristics if n != "estimate-then-act"]
            best = min(heuristics, key=lambda n: m[n]["mean"])  # the closest heuristic
            lines.append(
                f"| {r['config']} | `{r['env'].split('/')[1]}` | {r['seed']} | {r['episodes']} | "
                f"{r['return']:.4f} +- {r['ci95']:.4f} | {r['clairvoyant']:.4f} | "
                f"{r['blind']:.4f} | {100 * t['fraction']:.1f} % ({100 * t['ci95'][0]:.1f} to "
                f"{100 * t['ci95'][1]:.1f}){bracket} | {m['blind']['mean']:+.4f} +- "
                f"{m['blind']['ci95']:.4f} | {best}: {m[best]['mean']:+.4f} +- "
                f"{m[best]['ci95']:.4f} | {m['estimate-then-act']['mean']:+.4f} +- "
                f"{m['estimate-then-act']['ci95']:.4f} | {r['timesteps']:,} | "
                f"{r['train_s']:.0f} s |"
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
        "gaps": {f"{r['config']}/{r['env']}/{r['seed']}": r["gap"] for r in plain},
        "median_gap": float(np.median([r["gap"] for r in plain])) if plain else None,
        "touch_recovered": {
            f"{r['config']}/{r['env']}/{r['seed']}": r["touch"]["return"]["fraction"]
            for r in tactile
        },
    }
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
