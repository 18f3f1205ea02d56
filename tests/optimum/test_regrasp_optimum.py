"""Dynamic programming for Regrasp: exact against brute force, against Monte Carlo, and a
task where regrasping pays."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from visco_gym.model.backend import SCALAR
from visco_gym.optimum import OptimalRegraspPolicy, solve_regrasp
from visco_gym.tasks.regrasp import REGRASP, RegraspTask
from visco_gym.tasks.rng import uniforms_scalar

pytestmark = pytest.mark.heavy(15)  # seconds under -n 2: run first (tests/conftest.py)

SMALL = {
    "theta": {"range": [0.8, 1.2], "grid": 3, "initial": 1.0},
    "timing": {"max_preload": 0.5},
    "regrasp": {"duration": 0.25},
    "perturbation": {"delay": [0.25, 0.5], "spread": 0.0, "directions": 1},
}
# Two-step moves, during which a weak grasp of a heavy sphere may drop it.
SMALL_SLOW_MOVES = {
    **SMALL,
    "regrasp": {"duration": 0.5, "hold_fraction": 0.1},
    "object": {"mass": [0.2, 0.3], "friction": [0.3, 0.6]},
    "perturbation": {"delay": [0.25, 0.75], "spread": 0.0, "directions": 1},
}


def _actions(task: RegraspTask, regrasp: bool):
    n = len(task.thetas) - 1
    out = [(-1.0, 0.0), (1.0, 0.0)]
    if regrasp:
        out += [(0.0, 2.0 * j / n - 1.0) for j in range(n + 1)]
    return out


def _best_expected_return(task, params, actions, length: int) -> float:
    """The best mean over the perturbation delays of an open-loop action sequence's return.

    Every sequence of ``length`` actions, walked as a tree: a prefix is stepped once for its
    extensions (the transitions are pure), and a prefix after which every delay's episode has
    ended has one return, whatever follows; each sequence's return is the sum of its rewards,
    as a rollout gives it.
    """
    d_lo, d_hi = task.delay_steps
    episodes = [dict(params, delay=float(delay)) for delay in range(d_lo, d_hi + 1)]

    def best(nodes: list, depth: int) -> float:  # nodes: (state, return, ended) per delay
        if all(ended for _, _, ended in nodes):
            return sum(ret for _, ret, _ in nodes) / len(nodes)
        if depth == length:
            raise AssertionError("the sequence ended before the perturbation")
        value = -math.inf
        for action in actions:
            children = []
            for p, (state, ret, ended) in zip(episodes, nodes, strict=True):
                if not ended:
                    state, reward, terminated, _, _ = task.transition(p, state, action, SCALAR)
                    ret, ended = ret + reward, bool(terminated)
                children.append((state, ret, ended))
            value = max(value, best(children, depth + 1))
        return value

    return best([(task.initial_state(p, SCALAR), 0.0, False) for p in episodes], 0)


@pytest.mark.parametrize(
    ("config", "seed"),
    [(SMALL, 0), (SMALL, 1), (SMALL, 2), (SMALL_SLOW_MOVES, 0), (SMALL_SLOW_MOVES, 3)],
)
def test_dp_equals_brute_force_over_all_action_sequences(config, seed):
    """With one perturbation direction and magnitude the delay is the only randomness, which
    ends the episode, so closed-loop policies are open-loop sequences: enumerate them all."""
    task = RegraspTask(**config)
    params = task.sample(uniforms_scalar(seed, 0, task.random_slots))
    solution = solve_regrasp(task, params)
    length = task.max_preload_steps + task.move_steps + task.delay_steps[1]
    best = _best_expected_return(task, params, _actions(task, True), length)
    best_nr = _best_expected_return(task, params, _actions(task, False), length)
    assert solution.value == pytest.approx(best, rel=1e-12, abs=1e-12)
    assert solution.value_without_regrasp == pytest.approx(best_nr, rel=1e-12, abs=1e-12)


def test_dp_value_matches_monte_carlo_of_its_policy_in_the_environment():
    fixed = {
        "gamma": 0.5,
        "force": 5.0,
        "object": {"radius": 0.04, "mass": 0.15, "friction": 0.7},
        "perturbation": {"max_force": 4.0},
    }
    env = gym.make("visco_gym/RegraspAnalytic-v0", **fixed)
    task = env.unwrapped.task
    policy = OptimalRegraspPolicy(task)
    returns = []
    obs, info = env.reset(seed=0)
    value = solve_regrasp(task, info["task"]).value
    for _ in range(1500):
        done, ret = False, 0.0
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy(obs))
            ret += reward
            done = terminated or truncated
        returns.append(ret)
        obs, _ = env.reset()
    returns = np.array(returns)
    assert returns.mean() == pytest.approx(
        value, abs=4 * returns.std() / np.sqrt(len(returns)) + 1e-9
    )
    assert len(policy.cache) == 1  # every episode has the same observed quantities


def test_regrasping_pays_on_the_default_distribution():
    """The best never-regrasp policy is >= 5 % below the DP optimum's expected return."""
    task = RegraspTask()
    values = np.array(
        [
            (s.value, s.value_without_regrasp)
            for s in (
                solve_regrasp(task, task.sample(uniforms_scalar(i, 0, task.random_slots)))
                for i in range(60)
            )
        ]
    )
    optimum, never = values.mean(axis=0)
    assert (optimum - never) / abs(optimum) >= 0.05
    assert np.all(values[:, 0] >= values[:, 1] - 1e-12)


def test_policy_decodes_the_state_from_observations():
    task = RegraspTask()
    env = gym.make("visco_gym/RegraspAnalytic-v0")
    obs, info = env.reset(seed=3)
    solution = solve_regrasp(task, info["task"])
    from visco_gym.optimum.regrasp import decode_state

    assert decode_state(task, obs) == (0, False, 0, task.initial_index, False)
    command, target = solution.decide(0, False, 0, task.initial_index)
    action = solution(obs)  # read back as the environment reads an action
    assert int(task.command_of(action[0])) == command
    if command == REGRASP:  # the environment moves to the target
        assert int(task.theta_index_of(action[1])) == target
