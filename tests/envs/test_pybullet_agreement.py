"""The PyBullet environments against their analytic twins and against full stepping (issue 4).

On 200 seeded tasks with random actions, each simulated environment (fast-forward on, the
default) must agree with its analytic twin, G1-G3 within 10 % and the same survival on
>= 90 % of them; with fast-forward and with full 1 kHz stepping it must reach the same
survival on >= 95 % and an in-hand sag within 5 %.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # noqa: F401  (registers the ids)

TASKS = 200


def _close(state, reference, keys=("G1", "G2", "G3"), rtol=0.10) -> bool:
    return all(abs(state[k] - reference[k]) <= rtol * abs(reference[k]) for k in keys)


@pytest.fixture(scope="module")
def preload_outcomes():
    envs = {
        "stepped": gym.make("visco_gym/Preload-v0", timing={"fast_forward": False}),
        "fast": gym.make("visco_gym/Preload-v0"),
        "twin": gym.make("visco_gym/PreloadAnalytic-v0"),
    }
    rng = np.random.default_rng(0)
    outcomes = []
    for seed in range(TASKS):
        action = rng.uniform(-1, 1, 3).astype(np.float32)
        row = {}
        for name, env in envs.items():
            env.reset(seed=seed)
            row[name] = env.step(action)[4]
        outcomes.append(row)
    for env in envs.values():
        env.close()
    return outcomes


@pytest.mark.parametrize("mode", ["fast", "stepped"])
def test_preload_agrees_with_its_analytic_twin(preload_outcomes, mode):
    agree = [
        _close(row[mode], row["twin"]) and row[mode]["survived"] == row["twin"]["survived"]
        for row in preload_outcomes
    ]
    assert np.mean(agree) >= 0.90, np.mean(agree)


def test_preload_fast_forward_agrees_with_full_stepping(preload_outcomes):
    same_survival = [
        row["fast"]["survived"] == row["stepped"]["survived"] for row in preload_outcomes
    ]
    assert np.mean(same_survival) >= 0.95, np.mean(same_survival)
    sag = [_close(row["fast"], row["stepped"], ("sag",), 0.05) for row in preload_outcomes]
    assert np.mean(sag) >= 0.95, np.mean(sag)
    steps = [
        row["fast"]["physics_steps"] / row["stepped"]["physics_steps"] for row in preload_outcomes
    ]
    assert np.median(steps) < 0.25  # and it is what makes the episodes fast
