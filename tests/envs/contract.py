"""Contract checks every registered id passes (analytic and PyBullet alike)."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env


def check_env_without_warnings(env_id: str) -> None:
    """Gymnasium's checker, headless render modes included, reports no warning at all."""
    advertised = gym.make(env_id).unwrapped.metadata["render_modes"]  # what the class renders
    for render_mode in (None, *(m for m in ("rgb_array",) if m in advertised)):
        env = gym.make(env_id, render_mode=render_mode)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env.unwrapped)
        assert [str(w.message) for w in caught] == []
        env.close()


def check_runs_in_worker_processes(env_id: str, workers: int = 2) -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    from visco_gym.registration import spec_of

    # worker processes import the module that registers the task through the prefix
    spawnable = f"{spec_of(env_id).module}:{env_id}"
    env = gym.vector.AsyncVectorEnv(
        [lambda: gym.make(spawnable) for _ in range(workers)], context="spawn"
    )
    obs, _ = env.reset(seed=0)
    obs, reward, *_ = env.step(env.action_space.sample())
    assert obs.shape == (workers, *env.single_observation_space.shape)
    assert np.isfinite(reward).all()
    env.close()
    sb3 = make_vec_env(
        spawnable,
        n_envs=workers,
        seed=0,
        vec_env_cls=SubprocVecEnv,
        env_kwargs={"render_mode": None},  # SB3 asks for frames otherwise
    )
    sb3.reset()
    shape = (workers, *sb3.action_space.shape)
    obs, reward, _done, _ = sb3.step(np.zeros(shape, dtype=np.float32))
    assert obs.shape[0] == workers and np.isfinite(reward).all()
    sb3.close()
