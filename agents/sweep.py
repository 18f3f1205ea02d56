"""Hyperparameter sweeps on Ray Tune: each trial the existing trainer, reporting its evaluations.

A sweep config (``configs/sweeps/*.yaml``, :data:`SCHEMA`) names a base agent config, the
search space over its keys (hyperparameters, env config keys, anything of
``configs/agents/``), the seeds, the metric, the search and the scheduler. It is validated
before Ray starts: an unknown key, an empty space, a metric no trial reports or a swept key the
agent config does not have is one ``ValueError`` naming it.

Each trial is :func:`agents.train.train` (no second training loop) with one seed and the
trial's values. After every evaluation (SB3's ``EvalCallback``, on the same held-out seeded
tasks each time) it calls ``tune.report`` with the metrics of :data:`METRICS` and a checkpoint
(the SB3 model, its normalization and replay buffer), so that an ASHA scheduler can stop bad
trials early and an interrupted sweep resumes where it was (:func:`run` with ``resume``:
``Tuner.restore``; finished trials are kept as they are, unfinished ones continue from their
last checkpoint). A trial that raises is reported failed with its error; the others go on.

Ray runs embedded in this process with the machine's cores unless an address (or
``RAY_ADDRESS``) names a running cluster (:func:`visco_gym.parallel.init_ray`). Environments
are built inside the trial, so a PyBullet client belongs to the trial's process.

The output folder holds ``tune/`` (Ray Tune's experiment: trial folders, checkpoints,
results), ``trials.csv`` (per trial: values, seed, final metric, status, timesteps, wall time,
the Ray node), ``best.yaml`` (the best values as a ready ``configs/agents``-style config; over
a grid of seeds, the values with the best mean over the seeds) and ``sweep.png`` (the metric
against each swept key). docs/scale.md shows a sweep on a laptop and on a cluster.
"""

from __future__ import annotations

import copy
import csv
import json
import logging
import math
import os
import shutil
import tempfile
import time
from pathlib import Path

import yaml

from visco_gym.parallel import init_ray, require_ray
from visco_gym.tasks.config import Param, load_mapping, resolve

from . import config as agent_config
from .train import check, plain

# What a trial reports after each evaluation: name -> the mode a sweep optimizes it in.
METRICS = {
    "mean_reward": "max",  # the evaluation's mean return (SB3's EvalCallback)
    "gap": "min",  # (R_opt - R) / |R_opt|, R_opt the optimum's mean return on the same tasks
}
DISTRIBUTIONS = ("uniform", "loguniform", "int", "choice")

SCHEMA = {
    "agent": Param(
        "str",
        "",
        "the base agent config: a configs/agents YAML path, relative to this file (or absolute)",
    ),
    "overrides": Param(
        "mapping", {}, "agent config values of every trial (dotted keys, e.g. timesteps: 20000)"
    ),
    "space": Param(
        "mapping",
        {},
        "the swept agent config keys (dotted) -> {uniform: [low, high]}, {loguniform: [low, "
        "high]}, {int: [low, high]} or {choice: [values]}",
    ),
    "seeds": Param("ints", [0], "training seeds: every trial's values are trained on each", "", 0),
    "metric": Param(
        "str", "mean_reward", "the reported metric the sweep optimizes", choices=tuple(METRICS)
    ),
    "search": {
        "algorithm": Param(
            "str",
            "optuna",
            "'optuna': Optuna's TPE through Ray Tune's OptunaSearch, on one seed; 'grid': every "
            "combination of the choice lists and the seeds",
            choices=("optuna", "grid"),
        ),
        "trials": Param("int", 8, "trials Optuna samples (grid: ignored)", "", 1, 100_000),
        "seed": Param("int", 0, "seed of the search's sampler", "", 0, 2**31 - 1),
    },
    "scheduler": {
        "name": Param(
            "str",
            "asha",
            "'asha': Ray Tune's ASHA stops trials behind at each rung; 'fifo': every trial "
            "runs to the end",
            choices=("asha", "fifo"),
        ),
        "grace_period": Param(
            "int", 20_000, "ASHA: timesteps every trial trains before it can be stopped", "", 1
        ),
        "reduction_factor": Param("int", 2, "ASHA: 1 in this many trials go on at a rung", "", 2),
    },
    "resources": {
        "cpus_per_trial": Param("float", 1.0, "CPUs Ray reserves for each trial", "", 0.01, 1e3),
        "max_concurrent": Param(
            "int", 0, "trials at once (0: as many as the CPUs allow)", "", 0, 10_000
        ),
    },
}


def load(path: str | Path, trials: int | None = None, timesteps: int | None = None) -> dict:
    """Return a validated sweep config: the resolved sweep and its base agent config.

    The base agent config is checked with the first value of every swept key (a key the agent
    config does not have, or a value of the wrong type, fails here); the values the trials
    sample are theirs to try (a trial that fails is reported failed). ``trials`` and
    ``timesteps`` override ``search.trials`` and the base config's ``timesteps``.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"sweep config file not found: {str(path)!r}")
    sweep = resolve(SCHEMA, load_mapping(path))
    if trials is not None:
        if not (isinstance(trials, int) and trials >= 1):
            raise ValueError(f"--trials must be a positive integer, got {trials!r}")
        sweep["search"]["trials"] = trials
    if not sweep["agent"]:
        raise ValueError("config key 'agent': the base agent config is required")
    agent_path = Path(sweep["agent"])
    if not agent_path.is_absolute():
        agent_path = (path.parent / agent_path).resolve()
    if not agent_path.is_file():
        raise ValueError(f"config key 'agent': no agent config at {str(agent_path)!r}")
    sweep["agent"] = str(agent_path)
    overrides = dict(sweep["overrides"])
    if timesteps is not None:
        if not (isinstance(timesteps, int) and timesteps >= 1):
            raise ValueError(f"--timesteps must be a positive integer, got {timesteps!r}")
        overrides["timesteps"] = timesteps
    sweep["overrides"] = overrides
    space = sweep["space"]
    if not space:
        raise ValueError("config key 'space': the search space is empty; sweep at least one key")
    for key, spec in space.items():
        _check_distribution(key, spec, sweep["search"]["algorithm"])
    if sweep["search"]["algorithm"] == "optuna" and len(sweep["seeds"]) != 1:
        raise ValueError(
            "config key 'seeds': Optuna compares trials on one seed, got "
            f"{sweep['seeds']!r}; sweep seeds with search.algorithm: grid"
        )
    first = {key: _first_value(spec) for key, spec in space.items()}
    try:
        base = trial_config(sweep, first, sweep["seeds"])
        check(base)  # the environment and the model, built once
    except ValueError as exc:
        raise ValueError(f"config key 'space' (with each key's first value): {exc}") from None
    if sweep["metric"] == "gap" and _optimum_of(base) is None:
        raise ValueError(
            f"config key 'metric': {base['env']} has no optimum to report 'gap' against; "
            "use 'mean_reward'"
        )
    if sweep["scheduler"]["grace_period"] > base["timesteps"]:
        raise ValueError(
            f"config key 'scheduler.grace_period': {sweep['scheduler']['grace_period']} exceeds "
            f"the trials' timesteps {base['timesteps']}"
        )
    sweep["base"] = base
    return sweep


def _check_distribution(key: str, spec, algorithm: str) -> None:
    where = f"config key 'space.{key}'"
    if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
        raise ValueError(
            f"{where}: expected one of {{uniform: [low, high]}}, {{loguniform: [low, high]}}, "
            f"{{int: [low, high]}}, {{choice: [values]}}; got {spec!r}"
        )
    ((kind, values),) = spec.items()
    if kind == "choice":
        if not isinstance(values, list) or not values:
            raise ValueError(f"{where}: choice needs a non-empty list, got {values!r}")
        return
    if algorithm == "grid":
        raise ValueError(f"{where}: a grid search takes choice lists only, got {kind}")
    numbers = isinstance(values, list) and len(values) == 2
    numbers = numbers and all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in values
    )
    if not numbers or values[0] >= values[1]:
        raise ValueError(f"{where}: {kind} needs [low, high] with low < high, got {values!r}")
    if kind == "loguniform" and values[0] <= 0:
        raise ValueError(f"{where}: loguniform needs low > 0, got {values!r}")
    if kind == "int" and not all(isinstance(v, int) for v in values):
        raise ValueError(f"{where}: int needs integer bounds, got {values!r}")


def _first_value(spec: dict):
    return next(iter(spec.values()))[0]


def trial_config(sweep: dict, values: dict, seeds) -> dict:
    """Return the agent config of one trial: the base, the overrides, the values, the seeds.

    Dotted keys set one entry, inside a mapping too (``hyperparameters.learning_rate`` keeps
    the base's other hyperparameters).
    """
    mapping = load_mapping(sweep["agent"])
    for key, value in {**sweep["overrides"], **values}.items():
        *path, leaf = key.split(".")
        node = mapping
        for part in path:
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            elif not isinstance(child, dict):
                raise ValueError(f"config key {key!r}: {part!r} is not a mapping")
            node = child
        node[leaf] = copy.deepcopy(value)
    mapping["seeds"] = [int(s) for s in seeds]
    return agent_config.load(mapping)


def _optimum_of(cfg: dict):
    """Return the task's optimum policy of an agent config's environment, or None."""
    from visco_gym.registration import spec_of

    spec = spec_of(cfg["env"])
    if spec.reference is None:
        return None
    from visco_gym.policies import OptimalPolicy

    return OptimalPolicy()


def param_space(sweep: dict) -> dict:
    """Return Ray Tune's ``param_space`` of a sweep: the swept keys and the seed."""
    from ray import tune

    grid = sweep["search"]["algorithm"] == "grid"
    space = {}
    for key, spec in sweep["space"].items():
        ((kind, values),) = spec.items()
        if kind == "choice":
            space[key] = tune.grid_search(values) if grid else tune.choice(values)
        elif kind == "uniform":
            space[key] = tune.uniform(*values)
        elif kind == "loguniform":
            space[key] = tune.loguniform(*values)
        else:  # int: both bounds included
            space[key] = tune.randint(values[0], values[1] + 1)
    seeds = sweep["seeds"]
    space["seed"] = tune.grid_search(seeds) if grid else seeds[0]
    return space


# --- the trial ------------------------------------------------------------------------------
def _node() -> str:
    import ray

    return ray.get_runtime_context().get_node_id()


def trial(values: dict, sweep: dict) -> None:
    """One trial: train the sweep's agent config with ``values`` (a seed among them).

    Reports :data:`METRICS` (and ``timesteps``, ``node``) with a checkpoint after every
    evaluation; resumes from Tune's checkpoint when Ray restores the trial.
    """
    from ray import tune
    from stable_baselines3.common.callbacks import BaseCallback

    from visco_gym.evaluation import play

    from .train import _checkpoint_files, _save_checkpoint, latest_checkpoint, run_folder, train

    values = dict(values)
    seed = int(values.pop("seed"))
    cfg = trial_config(sweep, values, [seed])
    out = Path(tune.get_context().get_trial_dir()) / "run"
    run = run_folder(out, seed)
    wall_before, resume = 0.0, False
    restored = tune.get_checkpoint()
    if restored is not None:  # continue from Tune's checkpoint, not from a later local one
        shutil.rmtree(run / "checkpoints", ignore_errors=True)
        with restored.as_directory() as folder:
            shutil.copytree(Path(folder) / "checkpoints", run / "checkpoints")
        steps, _ = latest_checkpoint(run)
        clock = _checkpoint_files(run, steps)["clock"]
        if clock.is_file():
            wall_before = json.loads(clock.read_text())["wall_time_s"]
        resume = True
    optimum = None
    if _optimum_of(cfg) is not None:  # for the gap, on the tasks every evaluation plays
        import gymnasium as gym

        env = gym.make(cfg["env"], **cfg["env_config"])
        evaluation = cfg["evaluation"]
        seeds = range(evaluation["seed"], evaluation["seed"] + evaluation["episodes"])
        optimum_episodes = play(env, _optimum_of(cfg), seeds, sequential=True)  # the same tasks
        env.close()
        optimum = sum(e["return"] for e in optimum_episodes) / len(optimum_episodes)
    start = time.perf_counter()
    node = _node()

    def metrics(mean_reward: float, timesteps: int) -> dict:
        out = {"mean_reward": float(mean_reward), "timesteps": int(timesteps), "node": node}
        out["wall_time_s"] = wall_before + time.perf_counter() - start
        if optimum is not None:
            out["gap"] = (optimum - mean_reward) / abs(optimum) if optimum else math.nan
            out["optimum"] = optimum
        return out

    class Report(BaseCallback):
        """After each evaluation: tune.report with a checkpoint of the model."""

        def _on_step(self) -> bool:
            model = self.model
            reported = metrics(self.parent.last_mean_reward, model.num_timesteps)
            with tempfile.TemporaryDirectory() as folder:
                _save_checkpoint(model, Path(folder), reported["wall_time_s"])
                tune.report(reported, checkpoint=tune.Checkpoint.from_directory(folder))
            return True

    result = train(
        cfg,
        out,
        seed,
        resume=resume,
        progress_bar=False,
        overwrite=not resume,
        after_evaluation=Report(),
    )
    if result["evaluations"]:  # the final timesteps, with the last evaluation's figures
        tune.report(metrics(result["evaluations"][-1]["mean_reward"], result["timesteps"]))


# --- the sweep ------------------------------------------------------------------------------
def run(
    config: str | Path,
    out: str | Path | None = None,
    address: str | None = None,
    trials: int | None = None,
    timesteps: int | None = None,
    resume: bool = False,
) -> dict:
    """Run (or resume) a sweep; write ``trials.csv``, ``best.yaml`` and ``sweep.png``.

    Parameters
    ----------
    config : str or Path
        The sweep config YAML (``configs/sweeps/*.yaml``).
    out : str or Path, optional
        The output folder (default ``runs/sweeps/<config name>``).
    address : str, optional
        A running Ray cluster's address (default ``RAY_ADDRESS``, else Ray embedded here).
    trials, timesteps : int, optional
        Override the config's ``search.trials`` and the trials' training steps.
    resume : bool
        Continue the sweep in ``out`` (``Tuner.restore``): finished trials are kept, the
        unfinished and the errored ones continue from their last checkpoints.

    Returns
    -------
    dict
        ``out``, ``trials`` (the rows of trials.csv), ``best`` (the best values, their metric).
    """
    require_ray("visco-gym sweep")
    sweep = load(config, trials, timesteps)  # a bad config stops here, before Ray starts
    out = Path(out) if out is not None else Path("runs") / "sweeps" / Path(config).stem
    out = out.resolve()
    experiment = out / "tune"
    if resume and not experiment.is_dir():
        raise ValueError(f"--resume: no sweep in {str(out)!r} to resume")
    if not resume and experiment.exists():
        raise ValueError(f"--out: {str(out)!r} already holds a sweep; use --resume or another")
    init_ray(address)
    # Tune's console output (status tables, a summary box when interrupted) off: the command
    # reports, the experiment folder keeps every trial's log
    os.environ.setdefault("RAY_AIR_NEW_OUTPUT", "0")
    from ray import tune

    trainable = tune.with_resources(
        tune.with_parameters(trial, sweep=sweep), {"cpu": sweep["resources"]["cpus_per_trial"]}
    )
    if resume:
        tuner = tune.Tuner.restore(
            str(experiment), trainable, resume_unfinished=True, resume_errored=True
        )
    else:
        out.mkdir(parents=True, exist_ok=True)
        (out / "sweep.yaml").write_text(yaml.safe_dump(plain(_public(sweep)), sort_keys=False))
        tuner = tune.Tuner(
            trainable,
            param_space=param_space(sweep),
            tune_config=_tune_config(sweep),
            run_config=tune.RunConfig(
                name="tune",
                storage_path=str(out),
                verbose=0,
                failure_config=tune.FailureConfig(max_failures=0),
                checkpoint_config=tune.CheckpointConfig(num_to_keep=1),
            ),
        )
    # Tune logs each failed trial's traceback; the rows name the error, its error.txt has it all
    quiet = logging.getLogger("ray.tune")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)
    try:
        grid = tuner.fit()
    finally:
        quiet.setLevel(level)
    rows = trial_rows(grid, sweep)
    write_trials(rows, sweep, out / "trials.csv")
    best = best_values(rows, sweep)
    if best is not None:
        write_best(best, sweep, out / "best.yaml")
    plot(rows, sweep, out / "sweep.png")
    unfinished = expected_trials(sweep) - sum(r["status"] in FINAL for r in rows)
    return {"out": str(out), "trials": rows, "best": best, "unfinished": unfinished}


FINAL = ("completed", "stopped early", "failed")  # a trial's statuses once Tune is done with it


def expected_trials(sweep: dict) -> int:
    """Return the number of trials a sweep runs: the grid's size, or Optuna's samples."""
    if sweep["search"]["algorithm"] == "optuna":
        return sweep["search"]["trials"]
    return len(sweep["seeds"]) * math.prod(len(v["choice"]) for v in sweep["space"].values())


def _public(sweep: dict) -> dict:
    return {k: v for k, v in sweep.items() if k != "base"}


def trial_folder(trial) -> str:
    """Return a trial's folder name under ``OUT/tune``: ``trial_<Tune's trial id>``."""
    return f"trial_{trial.trial_id}"


def _tune_config(sweep: dict):
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler, FIFOScheduler

    metric, mode = sweep["metric"], METRICS[sweep["metric"]]
    timesteps = sweep["base"]["timesteps"]
    scheduler = FIFOScheduler()
    if sweep["scheduler"]["name"] == "asha":
        scheduler = ASHAScheduler(
            time_attr="timesteps",
            max_t=timesteps,
            grace_period=sweep["scheduler"]["grace_period"],
            reduction_factor=sweep["scheduler"]["reduction_factor"],
        )
    search_alg, samples = None, 1
    if sweep["search"]["algorithm"] == "optuna":
        import optuna
        from ray.tune.search.optuna import OptunaSearch

        optuna.logging.set_verbosity(optuna.logging.WARNING)  # no line per study and trial
        search_alg = OptunaSearch(seed=sweep["search"]["seed"])
        samples = sweep["search"]["trials"]
    return tune.TuneConfig(
        metric=metric,
        mode=mode,
        search_alg=search_alg,
        scheduler=scheduler,
        num_samples=samples,
        max_concurrent_trials=sweep["resources"]["max_concurrent"] or None,
        trial_dirname_creator=trial_folder,
    )


def trial_rows(grid, sweep: dict) -> list[dict]:
    """Return one row per trial of a Tune ``ResultGrid``: values, metric, status, node."""
    keys = list(sweep["space"])
    timesteps = sweep["base"]["timesteps"]
    rows = []
    for result in grid:
        values = result.config or {}
        last = result.metrics or {}
        steps = last.get("timesteps")
        if result.error is not None:
            status = "failed"
        elif steps is None:
            status = "not started"
        elif steps >= timesteps:
            status = "completed"
        else:
            status = "stopped early" if sweep["scheduler"]["name"] == "asha" else "unfinished"
        rows.append(
            {
                "trial": Path(result.path).name if result.path else "",
                **{key: values.get(key) for key in keys},
                "seed": values.get("seed"),
                sweep["metric"]: last.get(sweep["metric"]),
                "status": status,
                "timesteps": steps,
                "wall_time_s": last.get("wall_time_s"),
                "node": last.get("node", ""),
                "error": _error_line(result.error),
            }
        )
    return sorted(rows, key=lambda row: row["trial"])


def _error_line(error) -> str:
    if error is None:
        return ""
    cause = getattr(error, "cause", None) or error
    return f"{type(cause).__name__}: {cause}".splitlines()[0][:300]


def write_trials(rows: list[dict], sweep: dict, path: Path) -> None:
    """Write the trials' rows as CSV."""
    fields = ["trial", *sweep["space"], "seed", sweep["metric"], "status", "timesteps"]
    fields += ["wall_time_s", "node", "error"]
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)


def best_values(rows: list[dict], sweep: dict) -> dict | None:
    """Return the best swept values and their metric (the mean over seeds), None if no trial.

    Trials of the same values on several seeds count together: the values whose seeds'
    mean of the metric is best, among those every seed of which finished.
    """
    metric, sign = sweep["metric"], 1.0 if METRICS[sweep["metric"]] == "max" else -1.0
    groups: dict = {}
    for row in rows:
        if row["status"] != "completed" or row[metric] is None or math.isnan(row[metric]):
            continue
        key = json.dumps([row[k] for k in sweep["space"]])
        groups.setdefault(key, []).append(row)
    if not groups:
        return None
    scored = {key: sum(r[metric] for r in group) / len(group) for key, group in groups.items()}
    key = max(scored, key=lambda k: sign * scored[k])
    return {
        "values": dict(zip(sweep["space"], json.loads(key), strict=True)),
        metric: scored[key],
        "seeds": sorted(r["seed"] for r in groups[key]),
    }


def write_best(best: dict, sweep: dict, path: Path) -> None:
    """Write the best values as a complete agent config (``visco-gym train --config``)."""
    cfg = trial_config(sweep, best["values"], sweep["seeds"])
    metric = sweep["metric"]
    header = (
        f"# The best trial values of the sweep {sweep['agent']!s}\n"
        f"# ({metric} {best[metric]:.6g}, mean over seeds {best['seeds']}): a complete agent "
        f"config,\n# visco-gym train --config {path.name}\n"
    )
    path.write_text(header + yaml.safe_dump(plain(cfg), sort_keys=False))


def plot(rows: list[dict], sweep: dict, path: Path) -> None:
    """Plot the final metric against each swept key (one panel each), by trial status."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    metric, keys = sweep["metric"], list(sweep["space"])
    fig, axes = plt.subplots(1, len(keys), figsize=(3.6 * len(keys), 3.2), squeeze=False)
    colours = {"completed": "#4c72b0", "stopped early": "#dd8452", "unfinished": "#8c8c8c"}
    for ax, key in zip(axes[0], keys, strict=True):
        ((kind, values),) = sweep["space"][key].items()
        categorical = kind == "choice" and not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in values
        )
        for status, colour in colours.items():
            shown = [r for r in rows if r["status"] == status and r[metric] is not None]
            if not shown:
                continue
            x = [
                values.index(r[key]) if categorical and r[key] in values else r[key] for r in shown
            ]
            ax.scatter(x, [r[metric] for r in shown], c=colour, s=22, label=status)
        if categorical:
            ax.set_xticks(range(len(values)), [str(v) for v in values], rotation=20)
        elif kind == "choice":  # numbers: at their values, each labelled
            ax.set_xticks(values, [f"{v:g}" for v in values])
        elif kind == "loguniform":
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel(key)
        ax.set_ylabel(metric)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    failed = sum(r["status"] == "failed" for r in rows)
    fig.suptitle(
        f"{Path(sweep['agent']).stem}: {len(rows)} trials"
        + (f", {failed} failed" if failed else ""),
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
