"""The PyBullet environments against their analytic twins and against full stepping (issue 4).

Each simulated environment plays 200 seeded tasks with random actions (the same actions in
every environment) three ways: with fast-forward (the default), with full 1 kHz stepping, and
as its analytic twin. Two episodes agree when both drop the object, or both reach the
perturbation test with G1-G3 within 10 % and the same survival. Required: the simulated
environment agrees with its twin on >= 90 % of the tasks; fast-forward and full stepping reach
the same survival on >= 95 % and an in-hand sag within 5 % on >= 95 %.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # noqa: F401  (registers the ids)
from visco_gym.envs.agreement import TWINS, play_episode, reached_test, same_outcome

TASKS = 200


@pytest.fixture(scope="module", params=list(TWINS))
def outcomes(request):
    family = request.param
    envs = {
        "stepped": gym.make(f"visco_gym/{family}", timing={"fast_forward": False}),
        "fast": gym.make(f"visco_gym/{family}"),
        "twin": gym.make(f"visco_gym/{TWINS[family]}"),
    }
    rows = [{name: play_episode(env, seed) for name, env in envs.items()} for seed in range(TASKS)]
    for env in envs.values():
        env.close()
    return family, rows


@pytest.mark.parametrize("mode", ["fast", "stepped"])
def test_agrees_with_its_analytic_twin(outcomes, mode):
    family, rows = outcomes
    agree = np.mean([same_outcome(row[mode], row["twin"]) for row in rows])
    assert agree >= 0.90, f"{family}: {agree:.3f}"


def test_fast_forward_agrees_with_full_stepping(outcomes):
    family, rows = outcomes
    same_survival = np.mean([r["fast"]["survived"] == r["stepped"]["survived"] for r in rows])
    assert same_survival >= 0.95, f"{family}: {same_survival:.3f}"
    both_tested = [r for r in rows if reached_test(r["fast"]) and reached_test(r["stepped"])]
    assert len(both_tested) >= 0.8 * TASKS
    sag = np.mean(
        [
            abs(r["fast"]["sag"] - r["stepped"]["sag"]) <= 0.05 * r["stepped"]["sag"]
            for r in both_tested
        ]
    )
    assert sag >= 0.95, f"{family}: {sag:.3f}"
    steps = np.median([r["fast"]["physics_steps"] / r["stepped"]["physics_steps"] for r in rows])
    assert steps < 0.6, f"{family}: {steps:.2f}"  # and it is what makes the episodes fast
