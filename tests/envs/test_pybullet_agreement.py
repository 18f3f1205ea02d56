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

TASKS = 200
FAMILIES = {"Preload": "PreloadAnalytic", "Regrasp": "RegraspAnalytic"}


def _play(env, seed: int) -> dict:
    """The last ``info`` of an episode on task ``seed`` with random actions seeded by it."""
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    while True:
        action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        *_, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return info


def _tested(info: dict) -> bool:
    """Reached the perturbation test (Preload always tests what it holds)."""
    return not info["dropped"] and info.get("perturbed", True)


def _agree(a: dict, b: dict) -> bool:
    if a["dropped"] and b["dropped"]:
        return True
    if not (_tested(a) and _tested(b)):
        return False
    close = all(abs(a[k] - b[k]) <= 0.10 * abs(b[k]) for k in ("G1", "G2", "G3"))
    return close and a["survived"] == b["survived"]


@pytest.fixture(scope="module", params=list(FAMILIES))
def outcomes(request):
    family = request.param
    envs = {
        "stepped": gym.make(f"visco_gym/{family}-v0", timing={"fast_forward": False}),
        "fast": gym.make(f"visco_gym/{family}-v0"),
        "twin": gym.make(f"visco_gym/{FAMILIES[family]}-v0"),
    }
    rows = [{name: _play(env, seed) for name, env in envs.items()} for seed in range(TASKS)]
    for env in envs.values():
        env.close()
    return family, rows


@pytest.mark.parametrize("mode", ["fast", "stepped"])
def test_agrees_with_its_analytic_twin(outcomes, mode):
    family, rows = outcomes
    agree = np.mean([_agree(row[mode], row["twin"]) for row in rows])
    assert agree >= 0.90, f"{family}: {agree:.3f}"


def test_fast_forward_agrees_with_full_stepping(outcomes):
    family, rows = outcomes
    same_survival = np.mean([r["fast"]["survived"] == r["stepped"]["survived"] for r in rows])
    assert same_survival >= 0.95, f"{family}: {same_survival:.3f}"
    both_tested = [r for r in rows if _tested(r["fast"]) and _tested(r["stepped"])]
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
