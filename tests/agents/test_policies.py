"""Each heuristic on hand-made tasks whose best action is known (the optimum agrees)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # registers the ids
from agents.evaluate import play
from agents.policies import (
    FixedPreload,
    GreedyPreload,
    GreedyRegrasp,
    NeverRegrasp,
    OptimalPolicy,
    RandomPolicy,
    SymmetricRegrasp,
)
from visco_gym.optimum import optimal_preload
from visco_gym.tasks.regrasp import LIFT, REGRASP

SEEDS = range(5)


def _preload_env(**overrides):
    return gym.make("visco_gym/PreloadAnalytic-v0", **overrides)


def _expected(env, policy, seed):
    """Expected reward of the policy's action and the optimum's value on task ``seed``."""
    base = env.unwrapped
    obs, info = env.reset(seed=seed)
    policy.reset(base, obs, info)
    action = np.clip(policy.act(obs), -1, 1).tolist()
    value = float(base.task.expected_reward(base._params, *base.task.decode(action)))
    return value, optimal_preload(base.task, base._params)


def test_no_preload_is_optimal_when_waiting_costs_most():
    env = _preload_env(action={"offset": 0.0, "force": 5.0}, reward={"time_cost": 5.0})
    for seed in SEEDS:
        value, best = _expected(env, FixedPreload("no-preload", 0.0), seed)
        assert best.physical["preload"] == pytest.approx(0.0, abs=1e-6)
        assert value >= best.value - 1e-9


def test_longest_preload_is_optimal_when_waiting_is_free_and_stiffness_pays():
    # G1 and G2 rise with the preload under normal force; survival and G3 do not count.
    env = _preload_env(
        action={"offset": 0.0, "force": 5.0},
        reward={"time_cost": 0.0, "metric_weights": [0.3, 0.3, 0.0], "survival": 0.0},
    )
    for seed in SEEDS:
        value, best = _expected(env, FixedPreload("longest-preload", None), seed)
        assert best.physical["preload"] == pytest.approx(10.0, abs=1e-3)
        assert value == pytest.approx(best.value, rel=1e-6)


def test_greedy_preload_finds_the_best_pose_when_there_is_nothing_to_wait_for():
    env = _preload_env(action={"preload": 0.0})
    for seed in SEEDS:
        value, best = _expected(env, GreedyPreload(), seed)
        assert value >= best.value - best.bound - 0.01 * abs(best.value)


def test_fixed_preload_uses_offset_zero_and_the_largest_safe_force():
    env = _preload_env()
    base = env.unwrapped
    obs, info = env.reset(seed=3)
    policy = FixedPreload("no-preload", 0.0)
    policy.reset(base, obs, info)
    preload, offset, force = base.task.decode(policy.act(obs).tolist())
    assert preload == pytest.approx(0.0, abs=1e-6) and offset == pytest.approx(0.0, abs=1e-6)
    assert force == pytest.approx(min(info["task"]["crush_force"], 15.0), rel=1e-6)


def test_random_policy_is_seeded_and_covers_the_box():
    env = _preload_env()
    a, b = RandomPolicy(7), RandomPolicy(7)
    obs, info = env.reset(seed=0)
    for p in (a, b):
        p.reset(env.unwrapped, obs, info)
    actions = np.array([a.act(obs) for _ in range(400)])
    assert np.array_equal(actions[:5], np.array([b.act(obs) for _ in range(5)]))
    assert actions.min() < -0.95 and actions.max() > 0.95


# --- Regrasp: equal elastic fingertips, so theta = pi/3 is best at every time ------------------

EQUAL = {"material": {"elastic": 359344.0, "nu": 0.48}, "others_modulus": 359344.0}


def _regrasp_env(**overrides):
    return gym.make("visco_gym/RegraspAnalytic-v0", **{**EQUAL, **overrides})


def _decisions(env, policy, seed):
    episode = play(env, policy, [seed])[0]
    task = env.unwrapped.task
    return [
        (int(task.command_of(a[0])), int(task.theta_index_of(a[1]))) for a in episode["actions"]
    ]


def test_symmetric_grasp_is_optimal_with_equal_fingertips_and_costly_waiting():
    env = _regrasp_env(reward={"time_cost": 1.0, "regrasp_cost": 1.0})
    task = env.unwrapped.task
    for seed in SEEDS:
        ours, best = (
            _decisions(env, SymmetricRegrasp(), seed),
            _decisions(env, OptimalPolicy(), seed),
        )
        assert ours[0][0] == best[0][0] == LIFT  # lift at once, at the symmetric grasp
        assert abs(task.thetas[task.initial_index] - math.pi / 3) < 0.03


def test_never_regrasp_matches_the_optimum_when_regrasps_cost_too_much():
    env = gym.make("visco_gym/RegraspAnalytic-v0", reward={"regrasp_cost": 100.0})
    for seed in SEEDS:
        ours = play(env, NeverRegrasp(), [seed])[0]
        best = play(env, OptimalPolicy(), [seed])[0]
        assert ours["return"] == pytest.approx(best["return"], abs=1e-12)
        assert ours["thetas"] == best["thetas"]  # never moved


def test_greedy_moves_to_the_best_angle_for_the_current_ages_then_lifts():
    # Elastic fingertips do not age, so the best angle now is the best angle at the test: the
    # optimum moves there at once too (near pi/3; fingertip 1's 2 F cos(theta) shifts it).
    env = _regrasp_env(theta={"initial": 0.8}, reward={"regrasp_cost": 0.0, "time_cost": 0.0})
    task = env.unwrapped.task
    for seed in SEEDS:
        ours = _decisions(env, GreedyRegrasp(), seed)
        best_theta = play(env, OptimalPolicy(), [seed])[0]["thetas"][-1]  # at the test
        assert ours[0][0] == REGRASP
        assert task.thetas[ours[0][1]] == pytest.approx(best_theta)
        assert abs(best_theta - math.pi / 3) < 0.1
        free = [d for d in ours[1:] if d[0] != 0][:1]  # the first decision after arriving
        assert free and free[0][0] == LIFT


@pytest.mark.parametrize("env_id", sorted(i for i in visco_gym.env_ids() if "Analytic" in i))
def test_every_policy_asked_to_act_before_its_reset_says_so(env_id):
    """Each baseline and reference of each task, asked for an action before ``reset``: a
    ``RuntimeError`` that names the call to make (an ``AttributeError`` on ``task`` or
    ``_plan`` before); a fresh policy still copies and pickles (both look attributes up on an
    instance without them), and after its reset it acts."""
    import copy
    import pickle

    from visco_gym.policies import baselines

    env = gym.make(env_id)
    obs, info = env.reset(seed=0)
    spec = env.unwrapped.task_spec
    policies = baselines(env)
    if spec.references is not None:
        policies += list(spec.part("references")(env.unwrapped.task).values())
    assert len(policies) >= 5
    for policy in policies:
        for fresh in (policy, copy.deepcopy(policy), pickle.loads(pickle.dumps(policy))):
            with pytest.raises(RuntimeError, match=r"call reset\(env, obs, info\) .* before act"):
                fresh.act(obs)
        policy.reset(env.unwrapped, obs, info)
        action = policy.act(obs)
        assert action.shape == env.action_space.shape and np.all(np.isfinite(action))
    with pytest.raises(AttributeError, match="has no attribute 'colour'"):
        RandomPolicy().colour  # noqa: B018  (any other missing attribute stays one)
