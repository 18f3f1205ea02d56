"""Contract tests of the PyBullet environments (work in progress: issue 4)."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pybullet
import pytest
from gymnasium.utils.env_checker import check_env

from visco_gym.envs import PreloadEnv

ACTION = np.array([-0.6, 0.2, 0.3], dtype=np.float32)  # 2 s preload, 4 mm offset, 10 N


def test_gymnasium_and_sb3_check_env():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    for render_mode in (None, "rgb_array"):
        env = PreloadEnv(render_mode=render_mode)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env)
        # Expected: made without gymnasium.make, the checker cannot re-make it in the other
        # modes ('human' needs a display, which this machine has not).
        unexpected = [
            str(w.message) for w in caught if "alternative render modes" not in str(w.message)
        ]
        assert unexpected == []
        env.close()
    env = PreloadEnv()
    sb3_check_env(env)
    env.close()


def test_same_seed_same_episode():
    a, b = gym.make("visco_gym/Preload-v0"), gym.make("visco_gym/Preload-v0")
    a.reset(seed=11)
    b.reset(seed=11)
    out_a, out_b = a.step(ACTION), b.step(ACTION)
    assert out_a[1] == pytest.approx(out_b[1], abs=1e-9)
    for key in ("G1", "G2", "G3", "displacement"):
        assert out_a[4][key] == pytest.approx(out_b[4][key], rel=1e-9, abs=1e-12)
    # a reset rebuilds the world: replaying the seed later gives the same episode again
    a.reset(seed=12)
    a.step(ACTION)
    a.reset(seed=11)
    assert a.step(ACTION)[1] == pytest.approx(out_a[1], abs=1e-9)
    a.close()
    b.close()


def test_pickles_and_closes():
    env = PreloadEnv()
    env.reset(seed=3)
    clone = pickle.loads(pickle.dumps(env))
    clone.reset(seed=3)
    env.reset(seed=3)
    assert clone.step(ACTION)[1] == pytest.approx(env.step(ACTION)[1], abs=1e-9)
    client = env.scene.sim.client._client
    env.close()
    assert pybullet.getConnectionInfo(client)["isConnected"] == 0
    clone.close()


def test_bad_actions_and_render_modes():
    env = PreloadEnv(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.std() > 5
    with pytest.raises(ValueError, match="action must be finite"):
        env.step(np.array([np.nan, 0.0, 0.0]))
    *_, info = env.step(np.array([2.0, 0.0, 0.0]))
    assert info["action_clipped"] is True
    env.close()
    with pytest.raises(ValueError, match="render_mode must be None, 'rgb_array' or 'human'"):
        PreloadEnv(render_mode="video")


def test_agrees_with_the_analytic_twin_on_200_seeded_tasks():
    """Issue 4: G1-G3 within 10 % and the same survival on >= 90 % of 200 seeded tasks."""
    sim, twin = gym.make("visco_gym/Preload-v0"), gym.make("visco_gym/PreloadAnalytic-v0")
    rng = np.random.default_rng(0)
    agree = []
    for seed in range(200):
        action = rng.uniform(-1, 1, 3).astype(np.float32)
        sim.reset(seed=seed)
        twin.reset(seed=seed)
        s, t = sim.step(action)[4], twin.step(action)[4]
        close = all(abs(s[k] - t[k]) <= 0.10 * abs(t[k]) for k in ("G1", "G2", "G3"))
        agree.append(close and s["survived"] == t["survived"])
    sim.close()
    assert np.mean(agree) >= 0.90, np.mean(agree)
