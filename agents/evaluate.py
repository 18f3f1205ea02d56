"""Evaluation of a trained policy against the heuristics and the analytic optimum.

Every policy plays the same held-out seeded tasks (seeds ``seed, seed + 1, ...``) in the same
environment, so the comparison is paired: the same drawn object, perturbation and timing for
all. Reported per policy: the mean return with its 95 % confidence interval, the optimality
gap ``(R_opt - R_policy) / |R_opt|`` against the optimum executed in that environment, the
survival rate, the mean G1-G3 at the perturbation; for the learned policy the paired margin
over each baseline with its 95 % confidence interval. Written: ``report.md``, ``report.json``
and PNG plots (returns; per task, the learned and optimal preload and pose, or for Regrasp the
theta trajectories). For a task with a hidden material (the tactile tasks) the blind and
estimate-then-act references play too, and the report gives the fraction of the value of touch
the policy recovers, :func:`touch_recovered`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np

from visco_gym.evaluation import mean_ci, paired_margin, play
from visco_gym.parallel import check_workers, map_jobs
from visco_gym.policies import baselines

from .policies import LearnedPolicy

EVALUATION_SEED = 2_000_000  # held out from training (< 2e6) and its evaluations (1e6 + ...)


def summarize(results: dict[str, list[dict]], reference: str = "optimum") -> dict:
    """Per policy: mean return and CI, gap to ``reference``, survival, mean G at the test."""
    r_opt = np.mean([e["return"] for e in results[reference]])
    out = {}
    for name, episodes in results.items():
        returns = [e["return"] for e in episodes]
        mean, half = mean_ci(returns)
        tested = [e for e in episodes if not e["dropped"]]
        row = {
            "mean_return": mean,
            "ci95": half,
            "gap": float((r_opt - mean) / abs(r_opt)) if r_opt != 0 else math.nan,
            "survival_rate": float(np.mean([e["survived"] for e in episodes])),
            "drop_rate": float(np.mean([e["dropped"] for e in episodes])),
        }
        for key in ("G1", "G2", "G3"):
            values = [e[key] for e in tested if key in e]
            row[f"mean_{key}"] = float(np.mean(values)) if values else math.nan
        out[name] = row
    return out


def touch_recovered(
    results: dict, policy: str = "learned", resamples: int = 4000, seed: int = 0
) -> dict:
    """Return the fraction of the value of touch a policy recovers, with its 95 % CI.

    ``(R - R_blind) / (R_optimum - R_blind)`` over the shared tasks (the optimum of a tactile
    task is its clairvoyant plan), with a paired bootstrap over the tasks (``resamples``
    resamples of the task set, seeded: the same report for the same episodes) for the
    percentile interval: a ratio of two paired means has no exact t interval. For the
    realized returns, and for the expected returns where every episode has one.
    """
    out = {}
    keys = [("return", "return")]
    if all("expected_return" in e for eps in results.values() for e in eps):
        keys.append(("expected", "expected_return"))
    rng = np.random.default_rng(seed)
    n = len(results[policy])
    picks = rng.integers(0, n, (resamples, n))
    for label, key in keys:
        r, b, c = (
            np.array([e[key] for e in results[name]]) for name in (policy, "blind", "optimum")
        )
        gained, touch = r - b, c - b
        ratio = float(gained.mean() / touch.mean()) if touch.mean() != 0 else math.nan
        boot = gained[picks].mean(axis=1) / touch[picks].mean(axis=1)
        low, high = np.percentile(boot, [2.5, 97.5])
        out[label] = {"fraction": ratio, "ci95": [float(low), float(high)]}
    return out


def baseline_policies(env, seed: int = 0) -> list:
    """Return the policies a learned one is compared with.

    Random, the task's heuristics, the optimum, and for a task with a hidden material its blind
    and estimate-then-act references.
    """
    policies = baselines(env, seed)
    spec = env.unwrapped.task_spec
    if spec.references is not None:
        refs = spec.part("references")(env.unwrapped.task)
        policies += [refs["blind"], refs["estimate_then_act"]]
    return policies


def learned_blob(run: str | Path) -> dict:
    """Return a run's trained policy as bytes (config, model, normalization) for a worker.

    A worker on another machine of a cluster may not see the run folder: it gets the files.
    """
    from .train import CONFIG, MODEL, NORMALIZATION

    run = Path(run)
    if not (run / MODEL).is_file():
        raise ValueError(f"--run: no trained model in {str(run)!r} (expected {MODEL})")
    return {
        name: (run / name).read_bytes()
        for name in (CONFIG, MODEL, NORMALIZATION)
        if (run / name).is_file()
    }


def _learned_policy(blob: dict) -> LearnedPolicy:
    """Return the policy of a :func:`learned_blob`, loaded as from its run folder."""
    import tempfile

    import torch

    from .train import load_run

    with tempfile.TemporaryDirectory() as folder:
        for name, data in blob.items():
            (Path(folder) / name).write_bytes(data)
        model, cfg, normalization = load_run(folder)
    torch.set_num_threads(cfg["torch_threads"])
    return LearnedPolicy(model, normalization)


def _play_chunk(job) -> dict:
    """Play the named policies of a task on a chunk of seeds (one worker's share).

    ``job``: ``(env id, config, seeds, seed of the random policy, names, learned blob or
    None)``; the learned policy plays first, as ``"learned"``.
    """
    env_id, config, seeds, seed, names, blob = job
    env = gym.make(env_id, **config)
    out = {}
    if blob is not None:
        out["learned"] = play(env, _learned_policy(blob), seeds)
    for p in baseline_policies(env, seed):
        if p.name in names:
            out[p.name] = play(env, p, seeds)
    env.close()
    return out


def play_baselines(
    env_id: str,
    config: dict,
    seeds,
    seed: int = EVALUATION_SEED,
    workers: int = 1,
    progress=None,
    names=None,
    sequential: bool = False,
    address: str | None = None,
    learned: dict | None = None,
) -> dict:
    """Play every baseline of :func:`baseline_policies` on the seeded tasks.

    ``workers`` workers (:func:`visco_gym.parallel.map_jobs`: Ray's, on the cluster at
    ``address`` if given, else local processes) share the tasks in chunks; the random policy,
    whose one stream of actions runs through the tasks in order, plays them all in one job.
    The results do not depend on ``workers`` or ``address``. ``sequential``: the tasks of one
    environment seeded once with ``seeds[0]`` (``play``), played by this process. ``learned``:
    a :func:`learned_blob` that plays the tasks too, as ``"learned"``, first. Returns
    ``{name: episodes}`` in :func:`baseline_policies`' order (only ``names``, if given).
    """
    check_workers(workers)
    env = gym.make(env_id, **config)
    policies = baseline_policies(env, seed)
    if names is not None:
        unknown = sorted(set(names) - {p.name for p in policies})
        if unknown:
            env.close()
            raise ValueError(
                f"unknown baselines {unknown}; {env_id} has {[p.name for p in policies]}"
            )
        policies = [p for p in policies if p.name in names]
    order = [p.name for p in policies]
    seeds = [int(s) for s in seeds]
    if sequential or (workers == 1 and address is None):
        results = {}
        if learned is not None:
            if progress is not None:
                progress("learned")
            results["learned"] = play(env, _learned_policy(learned), seeds, sequential)
        for policy in policies:
            if progress is not None:
                progress(policy.name)
            results[policy.name] = play(env, policy, seeds, sequential)
        env.close()
        return results
    env.close()
    if progress is not None:
        playing = ["learned"] * (learned is not None) + order
        progress(f"{', '.join(playing)} ({workers} workers)")
    # the longest job first: random's one stream through every task, then chunks of the others
    jobs = [(env_id, config, seeds, seed, ["random"], None)] if "random" in order else []
    chunked = [name for name in order if name != "random"]
    size = max(1, min(25, math.ceil(len(seeds) / (4 * workers))))
    for i in range(0, len(seeds), size):
        chunk = seeds[i : i + size]
        if learned is not None:
            jobs.append((env_id, config, chunk, seed, [], learned))
        if chunked:
            jobs.append((env_id, config, chunk, seed, chunked, None))
    parts = map_jobs(_play_chunk, jobs, workers, address)
    results = {name: [] for name in ["learned"] * (learned is not None) + order}
    for part in parts:  # in the jobs' order: each name's chunks in the seeds' order
        for name, episodes in part.items():
            results[name] += episodes
    return results


def evaluate(
    run: str | Path,
    env_id: str | None = None,
    episodes: int = 200,
    out: str | Path | None = None,
    seed: int = EVALUATION_SEED,
    progress=None,
    workers: int = 1,
    baseline_results: dict | None = None,
    address: str | None = None,
) -> dict:
    """Evaluate the run's policy, every baseline and the optimum on the same seeded tasks.

    ``workers``: workers sharing every policy's tasks, the learned one's too (Ray's if
    installed, on the cluster at ``address`` if given; else local processes): the report does
    not depend on them. ``baseline_results``: the baselines' episodes on these tasks, if
    already played (:func:`play_baselines`; several runs of one task share them).
    """
    from .train import load_run

    if not (isinstance(episodes, int) and episodes >= 2):
        raise ValueError(f"--episodes must be an integer >= 2, got {episodes!r}")
    check_workers(workers)
    run = Path(run)
    model, cfg, _ = load_run(run)
    env_id = env_id or cfg["env"]
    env = gym.make(env_id, **cfg["env_config"])
    if env.observation_space.shape != model.observation_space.shape:
        raise ValueError(
            f"--env: {env_id} observes {env.observation_space.shape}, the policy of "
            f"{str(run)!r} expects {model.observation_space.shape}"
        )
    env.close()
    seeds = range(seed, seed + episodes)
    if baseline_results is not None and any(
        [e["seed"] for e in eps] != list(seeds) for eps in baseline_results.values()
    ):
        raise ValueError("baseline_results: not played on the evaluation's seeds")
    names = None if baseline_results is None else []
    results = play_baselines(
        env_id,
        cfg["env_config"],
        seeds,
        seed,
        workers,
        progress,
        names,
        address=address,
        learned=learned_blob(run),
    )
    if baseline_results is not None:
        results.update(baseline_results)
    summary = summarize(results)
    margins = {
        name: dict(zip(("mean", "ci95"), paired_margin(results, "learned", name), strict=True))
        for name in results
        if name != "learned"
    }
    report = {
        "run": str(run),
        "env": env_id,
        "algorithm": cfg["algorithm"],
        "episodes": episodes,
        "seeds": [seed, seed + episodes - 1],
        "summary": summary,
        "learned_minus": margins,
    }
    if "blind" in results:
        report["touch_recovered"] = touch_recovered(results)
    out = Path(out) if out is not None else run / f"evaluation_{env_id.split('/')[-1]}"
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.json").write_text(json.dumps({**report, "episodes_detail": results}, indent=1))
    (out / "report.md").write_text(_markdown(report))
    _plots(results, summary, out, env_id, env.unwrapped.task_spec.part("plot_actions"))
    report["out"] = str(out)
    return report


def _markdown(report: dict) -> str:
    lines = [
        f"# Evaluation of `{report['run']}` on `{report['env']}`",
        "",
        f"{report['episodes']} held-out seeded tasks (seeds {report['seeds'][0]}-"
        f"{report['seeds'][1]}), the same for every policy. Gap = (R_opt - R) / |R_opt|, "
        "R_opt the optimum executed in this environment.",
        "",
        "| policy | mean return (95 % CI) | gap | survival | dropped | G1 | G2 | G3 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, row in report["summary"].items():
        lines.append(
            f"| {name} | {row['mean_return']:.4f} +- {row['ci95']:.4f} | {100 * row['gap']:.1f} % "
            f"| {100 * row['survival_rate']:.1f} % | {100 * row['drop_rate']:.1f} % "
            f"| {row['mean_G1']:.0f} | {row['mean_G2']:.0f} | {row['mean_G3']:.0f} |"
        )
    lines += ["", "Learned minus each policy, paired over the tasks (mean, 95 % CI):", ""]
    for name, m in report["learned_minus"].items():
        lines.append(f"- {name}: {m['mean']:+.4f} +- {m['ci95']:.4f}")
    for label, t in report.get("touch_recovered", {}).items():
        what = "returns" if label == "return" else "expected returns (the outcome's draw averaged)"
        lines += [
            "",
            f"Value of touch recovered, (R - R_blind) / (R_clairvoyant - R_blind), {what}: "
            f"{100 * t['fraction']:.1f} % (95 % CI {100 * t['ci95'][0]:.1f} to "
            f"{100 * t['ci95'][1]:.1f} %, paired bootstrap over the tasks).",
        ]
    lines += ["", "Plots: `returns.png`, and the task's plot of learned against optimal actions."]
    return "\n".join(lines) + "\n"


def _plots(results: dict, summary: dict, out: Path, env_id: str, plot_actions=None) -> None:
    """Write the returns' bar chart and the task record's plot of the actions."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(summary)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    means = [summary[n]["mean_return"] for n in names]
    errors = [summary[n]["ci95"] for n in names]
    ax.bar(names, means, yerr=errors, capsize=4, color="#4c72b0")
    for i, n in enumerate(names):
        ax.annotate(
            f"gap {100 * summary[n]['gap']:.1f} %",
            (i, means[i]),
            ha="center",
            va="bottom",
            fontsize=7,
            xytext=(0, 6),
            textcoords="offset points",
        )
    ax.set_ylabel("mean return (95 % CI)")
    ax.set_title(env_id)
    plt.setp(ax.get_xticklabels(), rotation=20, ha="right")
    fig.tight_layout()
    fig.savefig(out / "returns.png", dpi=120)
    plt.close(fig)

    if plot_actions is not None:
        plot_actions(results, out)
