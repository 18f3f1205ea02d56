"""The expected-survival training reward: the same expectation, without the coin toss."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import visco_gym
from agents.wrappers import ExpectedSurvival
from visco_gym.model.backend import NUMPY
from visco_gym.tasks import common


def _lift_and_wait(env, seed):
    """Lift at once, keep until the test; the rewards and infos of the episode."""
    _, start = env.reset(seed=seed)
    rewards, infos = [], [start]
    action = np.array([1.0, 0.0], dtype=np.float32)
    while True:
        _, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        infos.append(info)
        action = np.array([-1.0, 0.0], dtype=np.float32)
        if terminated or truncated:
            return rewards, infos


# Magnitudes uniform on [0, 4 N]: the grasp lifted at once survives about half of the
# perturbations, on every task (measured: mean 0.53, each of 24 tasks between 0.43 and 0.63)
CONFIG = {"perturbation": {"max_force": [4.0, 4.0], "spread": 1.0}}
DRAWS = 4000  # Monte Carlo draws of the perturbation per task


def _monte_carlo_survival(task, params: dict, info: dict, rng) -> float:
    """Survival frequency of the test's grasp over fresh draws of the perturbation.

    Directions uniform over the configured ones, magnitudes uniform on [(1 - spread) P_max,
    P_max], each draw judged by the grasp's survived interval in its own direction: the
    sampling the environment does once per episode, repeated, not the wrapper's closed form.
    """
    entries, contacts = task.contacts(params, info["t_n"], info["t_t"], info["theta"], 1.0, NUMPY)
    u_dir, u_mag = rng.uniform(size=(2, DRAWS))
    psi, p = common.draw_perturbation(
        u_dir, u_mag, params["max_force"], task.config["perturbation"]
    )
    test = task.survival(params, entries, contacts, NUMPY, direction=psi)
    return float(np.mean((p >= test["survival_low"]) & (p <= test["survival_high"])))


def test_expected_survival_is_the_mean_of_the_drawn_outcomes():
    """Per task, the wrapper's survival reward is the Monte Carlo mean of the drawn outcomes.

    The config puts survival near one half (a wrapper returning 0 or 1 fails), and only the
    test's survival term changes: the rest of the episode's rewards are the plain ones.
    """
    plain = gym.make("visco_gym/RegraspAnalytic-v0", **CONFIG)
    wrapped = ExpectedSurvival(gym.make("visco_gym/RegraspAnalytic-v0", **CONFIG))
    task, rng = plain.unwrapped.task, np.random.default_rng(0)
    expected = []
    for seed in range(24):
        r_plain, infos = _lift_and_wait(plain, seed)
        r_wrapped, _ = _lift_and_wait(wrapped, seed)
        assert r_plain[:-1] == r_wrapped[:-1]  # nothing changes before the test
        last = infos[-1]
        assert last["perturbed"] and not last["dropped"]
        p = (r_wrapped[-1] - r_plain[-1] + last["survival"]) / task.config["reward"]["survival"]
        mc = _monte_carlo_survival(task, infos[0]["task"], last, rng)
        sigma = np.sqrt(max(mc * (1 - mc), 1.0 / DRAWS) / DRAWS)
        assert abs(p - mc) <= 4 * sigma + 1e-3, (seed, p, mc)
        expected.append(p)

    assert 0.3 <= np.mean(expected) <= 0.7  # survival is a real coin toss here
    assert sum(0.2 < p < 0.8 for p in expected) >= 20  # and uncertain on (nearly) every task


def test_expected_survival_needs_the_analytic_regrasp_task():
    with pytest.raises(ValueError, match="training_reward 'expected' needs"):
        ExpectedSurvival(gym.make("visco_gym/PreloadAnalytic-v0"))


@pytest.mark.parametrize(
    "env_id", ["visco_gym/TactilePreloadAnalytic-v0", "visco_gym/TactileRegraspAnalytic-v0"]
)
def test_expected_success_swaps_only_the_final_success_for_its_expectation(env_id):
    """The tactile tasks' training reward: every step's reward as the environment's but the
    last, where the realized success gives way to ``info["expected_success"]`` (the clairvoyant
    plan played on 12 tasks, so that successes happen)."""
    from visco_gym.wrappers import ExpectedSuccess

    spec = visco_gym.registration.spec_of(env_id)
    plain, wrapped = gym.make(env_id), ExpectedSuccess(gym.make(env_id))
    clairvoyant = spec.part("reference")
    swapped = []
    for seed in range(12):
        obs, start = plain.reset(seed=seed)
        wrapped.reset(seed=seed)
        policy = clairvoyant(plain.unwrapped.task, start["task"])
        done = False
        while not done:
            action = policy(obs)
            obs, r_plain, terminated, truncated, info = plain.step(action)
            _, r_wrapped, *_ = wrapped.step(action)
            done = terminated or truncated
            if not done:
                assert r_wrapped == r_plain
        assert r_wrapped == pytest.approx(
            r_plain - info["success"] + info["expected_success"], abs=1e-12
        )
        swapped.append(info["expected_success"])
    assert all(0.0 <= e <= plain.unwrapped.task.config["reward"]["success"] for e in swapped)
    assert max(swapped) > 0.5  # the clairvoyant plan succeeds in expectation on some task


@pytest.mark.parametrize(
    "env_id",
    [
        "CartPole-v1",
        "visco_gym/TactilePreload-v0",  # simulated
        "visco_gym/PreloadAnalytic-v0",  # reports no expected success: wrapped, it changed nothing
        "visco_gym/RegraspAnalytic-v0",  # its "expected" is ExpectedSurvival
    ],
)
def test_expected_success_needs_an_analytic_task_environment_reporting_it(env_id):
    from visco_gym.wrappers import ExpectedSuccess

    with pytest.raises(ValueError, match="training_reward 'expected' needs an analytic task"):
        ExpectedSuccess(gym.make(env_id))


def test_shaped_insertion_pulls_toward_the_clairvoyant_correction():
    """Tactile Regrasp's shaped training reward: the expected success, less 1 per mm of
    correction error. The clairvoyant plan (the best correction for the true material) pays no
    penalty; the same plan with its correction moved by a known offset pays exactly that offset's
    price, on either axis and in either direction (12 tasks)."""
    from visco_gym.wrappers import ExpectedSuccess, ShapedInsertion

    env_id = "visco_gym/TactileRegraspAnalytic-v0"
    spec = visco_gym.registration.spec_of(env_id)
    expected, shaped = ExpectedSuccess(gym.make(env_id)), ShapedInsertion(gym.make(env_id))
    low, high = expected.unwrapped.task.correction_bounds
    offsets = [(0.0, 0.0), (0.1, 0.0), (0.0, -0.05), (-0.2, 0.15)]  # in the action's unit
    checked = 0
    for seed in range(12):
        unit_offset = offsets[seed % len(offsets)]
        rewards = []
        for env in (expected, shaped):
            obs, start = env.reset(seed=seed)
            policy = spec.part("reference")(env.unwrapped.task, start["task"])
            done = False
            while not done:
                action = np.asarray(policy(obs), dtype=np.float32)
                last = action.copy()
                last[2:] = np.clip(last[2:] + np.asarray(unit_offset, dtype=np.float32), -1, 1)
                obs, reward, terminated, truncated, info = env.step(last)
                done = terminated or truncated
            rewards.append(reward)
        assert info["lifted"]  # the plan inserts, so the penalty applies
        # the offset in metres, as the action's clipped unit maps onto the correction range
        moved = [
            (float(np.float32(a + o)) - a) * (high - low) / 2 if abs(a + o) <= 1 else None
            for a, o in zip(action[2:].tolist(), unit_offset, strict=True)
        ]
        if None in moved:  # an offset past the action's bound: not this test's case
            continue
        penalty = ShapedInsertion.weight * sum(abs(m) for m in moved) / ShapedInsertion.scale
        assert rewards[1] == pytest.approx(rewards[0] - penalty, abs=1e-5), (seed, rewards)
        checked += 1
        if unit_offset == (0.0, 0.0):
            assert info["correction_error"] < 1e-8  # float32 actions: within 1e-8 m
    assert checked >= 10


def test_shaped_insertion_needs_the_tactile_regrasp_task():
    from visco_gym.wrappers import ShapedInsertion

    with pytest.raises(ValueError, match="training_reward 'shaped' needs"):
        ShapedInsertion(gym.make("visco_gym/TactilePreloadAnalytic-v0"))
