"""Contract checks every registered id passes (analytic and PyBullet alike)."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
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
    first, _ = env.reset(seed=0)  # worker i plays task seed i
    actions = np.stack([np.linspace(-0.8, 0.8, env.single_action_space.shape[0])] * workers).astype(
        np.float32
    )
    obs, reward, *_ = env.step(actions)
    env.close()
    assert obs.shape == (workers, *env.single_observation_space.shape)
    single = gym.make(env_id)
    for i in range(workers):  # each worker is the single environment on its seed
        start, _ = single.reset(seed=i)
        after, r, *_ = single.step(actions[i])
        assert np.array_equal(first[i], start) and np.array_equal(obs[i], after)
        assert reward[i] == pytest.approx(r, rel=1e-9, abs=1e-12)
    single.close()
    assert not np.array_equal(first[0], first[1])  # the workers play different tasks
    sb3 = make_vec_env(
        spawnable,
        n_envs=workers,
        seed=0,
        vec_env_cls=SubprocVecEnv,
        env_kwargs={"render_mode": None},  # SB3 asks for frames otherwise
    )
    start = sb3.reset()
    _, reward, _, _ = sb3.step(actions)
    sb3.close()
    single = gym.make(env_id)
    for i in range(workers):  # SB3 seeds worker i with 0 + i: the single env on that seed
        assert np.array_equal(start[i], first[i])
        single.reset(seed=i)
        assert reward[i] == pytest.approx(single.step(actions[i])[1], rel=1e-9, abs=1e-12)
    single.close()


# The reward as the sum of its terms in info, per task: (sign, key)
REWARD_TERMS = {
    "preload": ((1, "metric"), (1, "survival"), (-1, "time_cost"), (-1, "crush_cost")),
    "regrasp": ((1, "metric"), (1, "survival"), (-1, "time_cost"), (-1, "regrasp_cost")),
    "tactile_preload": ((1, "success"), (-1, "time_cost"), (-1, "crush_cost")),
    "tactile_regrasp": ((1, "success"), (-1, "time_cost"), (-1, "regrasp_cost")),
}
INFO_KEYS = ("G1", "G2", "G3", "survived", "dropped", "t_n", "t_t", "t_m", "time_used", "reward")


def check_info_and_reward_terms(env_id: str, seeds=range(3)) -> None:
    """Every step's info has the metrics, survival, ages, time and every reward term, and the
    reward is their signed sum (random actions on a few seeds)."""
    from visco_gym.registration import spec_of

    terms = REWARD_TERMS[spec_of(env_id).name]
    env = gym.make(env_id)
    for seed in seeds:
        env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        while True:
            action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
            _, reward, terminated, truncated, info = env.step(action)
            assert set(INFO_KEYS) <= set(info) and "action_clipped" in info
            assert np.isfinite([info["G1"], info["G2"], info["G3"]]).all()
            total = sum(sign * float(info[key]) for sign, key in terms)
            assert reward == pytest.approx(total, abs=1e-12) and reward == info["reward"]
            if terminated or truncated:
                break
    env.close()
