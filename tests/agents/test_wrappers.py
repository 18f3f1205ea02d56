"""The expected-survival training reward: the same expectation, without the coin toss."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # noqa: F401
from agents.wrappers import ExpectedSurvival


def _lift_and_wait(env, seed):
    """Lift at once, keep until the test; the rewards of the episode."""
    env.reset(seed=seed)
    rewards, infos = [], []
    action = np.array([1.0, 0.0], dtype=np.float32)
    while True:
        _, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        infos.append(info)
        action = np.array([-1.0, 0.0], dtype=np.float32)
        if terminated or truncated:
            return rewards, infos


def test_expected_survival_is_the_mean_of_the_drawn_outcomes():
    """Same task and actions: only the test's survival term changes, to its mean over draws."""
    plain = gym.make("visco_gym/RegraspAnalytic-v0", perturbation={"max_force": [3.0, 3.0]})
    wrapped = ExpectedSurvival(
        gym.make("visco_gym/RegraspAnalytic-v0", perturbation={"max_force": [3.0, 3.0]})
    )
    expected, drawn = [], []
    for seed in range(400):  # the same grasp at the test, perturbations drawn per seed
        r_plain, infos = _lift_and_wait(plain, seed)
        r_wrapped, _ = _lift_and_wait(wrapped, seed)
        assert r_plain[:-1] == r_wrapped[:-1]  # nothing changes before the test
        assert infos[-1]["perturbed"]
        expected.append(r_wrapped[-1] - r_plain[-1] + infos[-1]["survival"])
        drawn.append(infos[-1]["survival"])
    assert np.ptp(expected) < 0.2  # a probability per task, not a coin toss
    assert np.mean(drawn) == pytest.approx(np.mean(expected), abs=0.06)  # ~3 standard errors


def test_expected_survival_needs_the_analytic_regrasp_task():
    with pytest.raises(ValueError, match="training_reward 'expected' needs"):
        ExpectedSurvival(gym.make("visco_gym/PreloadAnalytic-v0"))
