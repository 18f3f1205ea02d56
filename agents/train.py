"""Training with Stable-Baselines3: one run folder per seed, resumable.

A run folder holds everything that reproduces and continues the run::

    config.yaml        the resolved agent config (with this run's seed)
    model.zip          the final model
    vecnormalize.pkl   the normalization statistics (when ``normalize`` is on)
    metrics.json       timesteps, wall-clock time, the evaluation curve
    checkpoints/       periodic model, replay buffer and normalization checkpoints
    eval/              SB3's evaluation log (evaluations.npz)
    tb/                TensorBoard logs

Training uses SB3's own pieces: ``make_vec_env``, ``VecNormalize``, ``EvalCallback`` (on the
same seeded tasks at every evaluation), ``CheckpointCallback`` and its progress bar. An
interrupted run (Ctrl-C) saves a checkpoint first; ``resume=True`` continues from the newest
checkpoint with its timestep count, normalization statistics, replay buffer and TensorBoard
run.
"""

from __future__ import annotations

import json
import re
import shutil
import time
from pathlib import Path

import numpy as np
import yaml
from stable_baselines3.common.callbacks import EvalCallback

from visco_gym.registration import spec_of
from visco_gym.tasks.base import resolve_reference
from visco_gym.wrappers import TeacherLabels

from . import config as agent_config

MODEL, NORMALIZATION, METRICS, CONFIG = (
    "model.zip",
    "vecnormalize.pkl",
    "metrics.json",
    "config.yaml",
)
TB_NAME = "run"  # TensorBoard run name inside tb/


class SameTasksEvalCallback(EvalCallback):
    """SB3's EvalCallback, on the same seeded tasks (from ``task_seed``) at every evaluation.

    A learning curve then compares policies rather than task draws.
    """

    def __init__(self, task_seed: int, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.task_seed = task_seed

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            self.eval_env.seed(self.task_seed)  # applied at the evaluation's reset
        return super()._on_step()


def make_vec_env(cfg: dict, seed: int, n_envs: int | None = None, training: bool = True):
    """Return the config's environment as an SB3 VecEnv (Monitor-wrapped), seeded with ``seed``.

    ``training`` applies the config's ``training_reward``; evaluations use the environment's.
    ``vec_env: native`` steps the task's own vector environment (:mod:`agents.vec_env`, under
    SB3's ``VecMonitor``), for the evaluations too (one environment: bitwise the single one).
    """
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    n = cfg["n_envs"] if n_envs is None else n_envs
    if cfg["vec_env"] == "native":  # numpy-batched, evaluations too (as SB3's EvalCallback wants)
        from stable_baselines3.common.vec_env import VecMonitor

        from .vec_env import NativeVecEnv

        venv = NativeVecEnv(cfg["env"], n, {"render_mode": None, **cfg["env_config"]})
        venv.seed(seed)
        return VecMonitor(venv)
    subproc = cfg["vec_env"] == "subproc" and n > 1
    spec = spec_of(cfg["env"])
    # workers import the module that registers the task
    env_id = f"{spec.module}:{cfg['env']}" if subproc else cfg["env"]
    wrapper = None
    if training and cfg["training_reward"] != "realized":
        wrapper = resolve_reference(spec.training_rewards[cfg["training_reward"]])
    if training and cfg["algorithm"] == "dagger":  # the teacher's labels in the infos
        wrapper = TeacherLabels
    return sb3_make_vec_env(
        env_id,
        n_envs=n,
        seed=seed,
        # SB3 asks for rgb_array frames unless told otherwise: training renders nothing
        env_kwargs={"render_mode": None, **cfg["env_config"]},
        vec_env_cls=SubprocVecEnv if subproc else DummyVecEnv,
        wrapper_class=wrapper,
    )


def _normalized(cfg: dict, venv, training: bool = True):
    from stable_baselines3.common.vec_env import VecNormalize

    norm = cfg["normalize"]
    if not (norm["observation"] or norm["reward"]):
        return venv
    return VecNormalize(
        venv,
        norm_obs=norm["observation"],
        norm_reward=norm["reward"] and training,
        training=training,
        gamma=cfg["hyperparameters"].get("gamma", 0.99),
    )


def check(cfg: dict, seed: int | None = None) -> None:
    """Build the environment and the model once, without training: a bad config fails here."""
    seed = cfg["seeds"][0] if seed is None else seed
    try:  # the configured number of envs (SB3 checks batch sizes against it), in-process
        venv = make_vec_env({**cfg, "vec_env": "dummy"}, seed)
    except ValueError as exc:
        raise ValueError(f"config key 'env_config': {exc}") from None
    try:
        _model(cfg, _normalized(cfg, venv), seed, None)
    except (TypeError, ValueError, AssertionError) as exc:  # SB3 checks some by assert
        raise ValueError(f"config key 'hyperparameters': {exc}") from None
    finally:
        venv.close()


def _model(cfg: dict, venv, seed: int, tensorboard_log):
    from stable_baselines3.common.utils import LinearSchedule

    cls = agent_config.algorithm_class(cfg["algorithm"])
    hyperparameters = dict(cfg["hyperparameters"])
    for key in agent_config.SCHEDULED:
        start = agent_config.linear_start(key, hyperparameters.get(key))
        if start is not None:  # lin_<start>: from start at the beginning to 0 at the end
            hyperparameters[key] = LinearSchedule(start, 0.0, 1.0)
    if "action_noise" in hyperparameters:
        hyperparameters["action_noise"] = action_noise(
            hyperparameters["action_noise"], venv.action_space
        )
    return cls(
        agent_config.policy_class(cfg),
        venv,
        seed=seed,
        tensorboard_log=tensorboard_log,
        verbose=0,
        device="cpu",
        **hyperparameters,
    )


def action_noise(spec, action_space):
    """Return SB3's Gaussian exploration noise of a config's ``action_noise: {sigma: ...}``.

    ``sigma``: the standard deviation in the action's units, one number or one per action
    entry (an off-policy algorithm's exploration: TD3 explores with nothing else).
    """
    from stable_baselines3.common.noise import NormalActionNoise

    if not isinstance(spec, dict) or set(spec) != {"sigma"}:
        raise ValueError(
            f"config key 'hyperparameters.action_noise': expected {{sigma: number or list}}, "
            f"got {spec!r}"
        )
    shape = action_space.shape
    try:
        sigma = np.broadcast_to(np.asarray(spec["sigma"], dtype=np.float64), shape).copy()
    except (TypeError, ValueError):
        raise ValueError(
            "config key 'hyperparameters.action_noise.sigma': expected a number or "
            f"{shape[0]} numbers, got {spec['sigma']!r}"
        ) from None
    if not np.all(np.isfinite(sigma) & (sigma >= 0)):
        raise ValueError(
            "config key 'hyperparameters.action_noise.sigma': must be finite and >= 0, "
            f"got {spec['sigma']!r}"
        )
    return NormalActionNoise(mean=np.zeros(shape), sigma=sigma)


def run_folder(out: str | Path, seed: int) -> Path:
    """Return the folder of one seed's run under ``out``."""
    return Path(out) / f"seed_{seed}"


def latest_checkpoint(run: Path) -> tuple[int, Path] | None:
    """``(timesteps, model path)`` of the newest checkpoint of a run folder, or None."""
    found = []
    for path in (run / "checkpoints").glob("model_*_steps.zip"):
        match = re.fullmatch(r"model_(\d+)_steps\.zip", path.name)
        if match:
            found.append((int(match.group(1)), path))
    return max(found) if found else None


def _checkpoint_files(run: Path, steps: int) -> dict:
    folder = run / "checkpoints"
    return {
        "model": folder / f"model_{steps}_steps.zip",
        "replay": folder / f"model_replay_buffer_{steps}_steps.pkl",
        "normalization": folder / f"model_vecnormalize_{steps}_steps.pkl",
        "clock": folder / f"model_{steps}_steps.json",
    }


def _save_checkpoint(model, run: Path, wall_time: float) -> None:
    """Return what SB3's CheckpointCallback saves, plus the wall-clock time so far."""
    files = _checkpoint_files(run, model.num_timesteps)
    files["model"].parent.mkdir(parents=True, exist_ok=True)
    model.save(files["model"])
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        model.save_replay_buffer(files["replay"])
    if model.get_vec_normalize_env() is not None:
        model.get_vec_normalize_env().save(files["normalization"])
    files["clock"].write_text(json.dumps({"wall_time_s": wall_time}))


def train(
    cfg: dict,
    out: str | Path,
    seed: int,
    resume: bool = False,
    progress_bar: bool = True,
    extra_callbacks=(),
    overwrite: bool = False,
    after_evaluation=None,
) -> dict:
    """Train one seed of ``cfg`` into ``run_folder(out, seed)``; returns its metrics.

    ``resume`` continues from the newest checkpoint there (an error if there is none);
    ``overwrite`` deletes a run already there (otherwise an error). A KeyboardInterrupt saves
    a checkpoint, then propagates. ``after_evaluation``: an SB3 callback run after every
    evaluation (EvalCallback's ``callback_after_eval``: its ``parent`` holds the evaluation).
    """
    import torch
    from stable_baselines3.common.callbacks import (
        BaseCallback,
        CallbackList,
        CheckpointCallback,
    )
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(cfg["torch_threads"])
    run = run_folder(out, seed)
    cfg = {**cfg, "seeds": [seed]}
    n_envs = cfg["n_envs"]
    venv = _normalized(cfg, make_vec_env(cfg, seed))
    eval_env = _normalized(
        cfg, make_vec_env(cfg, cfg["evaluation"]["seed"], n_envs=1, training=False), False
    )
    wall_before = 0.0
    if resume:
        found = latest_checkpoint(run)
        if found is None:
            raise ValueError(f"--resume: no checkpoint in {str(run / 'checkpoints')!r}")
        steps, path = found
        files = _checkpoint_files(run, steps)
        if isinstance(venv, VecNormalize):
            venv = VecNormalize.load(files["normalization"], venv.venv)
        model = agent_config.algorithm_class(cfg["algorithm"]).load(
            path, env=venv, device="cpu", tensorboard_log=str(run / "tb")
        )
        if files["replay"].exists():
            model.load_replay_buffer(files["replay"])
        if files["clock"].exists():
            wall_before = json.loads(files["clock"].read_text())["wall_time_s"]
    else:
        if overwrite and run.exists():
            shutil.rmtree(run)
        if run.exists() and any(run.iterdir()):
            raise ValueError(
                f"--out: {str(run)!r} already holds a run; use --resume or another folder"
            )
        run.mkdir(parents=True, exist_ok=True)
        model = _model(cfg, venv, seed, str(run / "tb"))
    (run / CONFIG).write_text(yaml.safe_dump(plain(cfg), sort_keys=False))

    start = time.perf_counter()
    every = max(1, cfg["evaluation"]["every"] // n_envs)

    class Clock(BaseCallback):
        """Saves the wall-clock time with each checkpoint (resumed runs add it up)."""

        def _on_step(self) -> bool:
            if self.n_calls % max(1, cfg["checkpoint_every"] // n_envs) == 0:
                files = _checkpoint_files(run, self.model.num_timesteps)
                files["clock"].parent.mkdir(parents=True, exist_ok=True)
                elapsed = wall_before + time.perf_counter() - start
                files["clock"].write_text(json.dumps({"wall_time_s": elapsed}))
            return True

    callbacks = CallbackList(
        [
            CheckpointCallback(
                save_freq=max(1, cfg["checkpoint_every"] // n_envs),
                save_path=str(run / "checkpoints"),
                name_prefix="model",
                save_replay_buffer=True,
                save_vecnormalize=True,
            ),
            Clock(),
            SameTasksEvalCallback(
                cfg["evaluation"]["seed"],
                eval_env,
                n_eval_episodes=cfg["evaluation"]["episodes"],
                eval_freq=every,
                log_path=str(run / "eval"),
                deterministic=True,
                verbose=0,
                callback_after_eval=after_evaluation,
            ),
            *extra_callbacks,
        ]
    )
    remaining = cfg["timesteps"] - model.num_timesteps
    try:
        if remaining > 0:
            model.learn(
                total_timesteps=remaining,
                callback=callbacks,
                progress_bar=progress_bar,
                tb_log_name=TB_NAME,
                reset_num_timesteps=not resume,
            )
    except KeyboardInterrupt:
        _save_checkpoint(model, run, wall_before + time.perf_counter() - start)
        venv.close()
        eval_env.close()
        raise
    wall = wall_before + time.perf_counter() - start
    model.save(run / MODEL)
    if isinstance(venv, VecNormalize):
        venv.save(run / NORMALIZATION)
    metrics = {
        "algorithm": cfg["algorithm"],
        "env": cfg["env"],
        "seed": seed,
        "timesteps": int(model.num_timesteps),
        "wall_time_s": wall,
        "evaluations": _evaluation_curve(run),
    }
    (run / METRICS).write_text(json.dumps(metrics, indent=2))
    venv.close()
    eval_env.close()
    return metrics


def train_job(job: tuple) -> dict:
    """Train one ``(cfg, out, seed)`` from scratch, quietly; its metrics (a worker's job).

    The job of :func:`visco_gym.parallel.map_jobs` when runs train in parallel
    (``benchmarks/results.py --workers``); a run already in the folder is replaced.
    """
    cfg, out, seed = job
    return train(cfg, out, seed, progress_bar=False, overwrite=True)


def _evaluation_curve(run: Path) -> list[dict]:
    path = run / "eval" / "evaluations.npz"
    if not path.exists():
        return []
    data = np.load(path)
    return [
        {"timesteps": int(t), "mean_reward": float(np.mean(r)), "std_reward": float(np.std(r))}
        for t, r in zip(data["timesteps"], data["results"], strict=True)
    ]


def plain(value):
    """Return a config as plain dicts and lists (tuples listed), ready for ``yaml.safe_dump``."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value


def load_run(run: str | Path):
    """Return the trained model, its config and its normalization (or None) from a run folder."""
    from stable_baselines3.common.vec_env import VecNormalize

    run = Path(run)
    if not (run / MODEL).is_file():
        raise ValueError(f"--run: no trained model in {str(run)!r} (expected {MODEL})")
    cfg = agent_config.load(run / CONFIG)
    model = agent_config.algorithm_class(cfg["algorithm"]).load(run / MODEL, device="cpu")
    normalization = None
    if (run / NORMALIZATION).is_file():
        venv = make_vec_env(cfg, 0, n_envs=1, training=False)
        normalization = VecNormalize.load(run / NORMALIZATION, venv)
        normalization.training = False
    return model, cfg, normalization
