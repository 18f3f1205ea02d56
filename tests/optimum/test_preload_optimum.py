"""The analytic optimum of Preload: agreement with brute force, and a non-trivial task."""

from __future__ import annotations

import numpy as np
import pytest

from visco_gym.optimum import optimal_preload
from visco_gym.tasks.preload import RANDOM_SLOTS, PreloadTask
from visco_gym.tasks.rng import uniforms_scalar

pytestmark = pytest.mark.heavy(25)  # seconds under -n 2: run first (tests/conftest.py)

TASK = PreloadTask()


def _params(seed: int) -> dict:
    return TASK.sample(uniforms_scalar(seed, 0, RANDOM_SLOTS))


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_optimum_beats_brute_force_random_search(seed):
    params = _params(seed)
    best = optimal_preload(TASK, params)
    rng = np.random.default_rng(seed)
    unit = rng.uniform(-1, 1, (60_000, 3))
    brute = TASK.expected_reward(params, *TASK.decode(tuple(unit.T))).max()
    assert best.value >= brute - 1e-9
    assert best.value + best.bound >= brute  # the bound covers the remaining gap
    assert best.bound < 0.1 * abs(best.value)
    assert np.all(np.abs(best.action) <= 1.0)
    assert best.value == pytest.approx(
        float(TASK.expected_reward(params, *TASK.decode(tuple(best.action.astype(float))))),
        rel=1e-6,
    )


def test_the_refinements_gradient_is_the_forward_difference_of_the_reward():
    """The batched gradient is L-BFGS-B's own scheme, point by point: inside the box scipy's
    forward differences of step 1e-6 (``approx_fprime``), at the upper edge a step back."""
    from scipy.optimize import approx_fprime

    from visco_gym.optimum._differences import batched_forward_differences
    from visco_gym.optimum.preload import FD_STEP, _expected

    params = _params(5)

    def scalar(a):
        return -float(_expected(TASK, params, np.asarray(a, dtype=float)))

    def backward(x):
        out = []
        for i in range(3):
            shifted = x.copy()
            shifted[i] -= 1e-6
            out.append((scalar(shifted) - scalar(x)) / (shifted[i] - x[i]))
        return np.array(out)

    loss = batched_forward_differences(lambda a: -_expected(TASK, params, a), -1.0, 1.0, FD_STEP)
    rng = np.random.default_rng(5)
    cases = [(x, approx_fprime(x, scalar, 1e-6)) for x in rng.uniform(-0.99, 0.99, (6, 3))]
    cases.append((np.ones(3), backward(np.ones(3))))
    for x, expected in cases:
        value, gradient = loss(x)
        assert value == pytest.approx(scalar(x), rel=1e-12)
        assert np.abs(expected).max() > 0.0  # a reward that moves with the action
        assert gradient == pytest.approx(expected, rel=1e-6, abs=1e-6 * np.abs(expected).max())


def test_expected_reward_is_the_mean_over_realized_perturbations():
    """Monte Carlo over the perturbation agrees with the closed-form expectation."""
    from visco_gym.model.backend import NUMPY

    params = _params(9)
    action = (3.0, 0.004, 7.0)
    n = 40_000
    rng = np.random.default_rng(0)
    n_dir = TASK.config["perturbation"]["directions"]
    batch = {k: np.full(n, v) for k, v in params.items()}
    batch["direction"] = 2 * np.pi / n_dir * rng.integers(0, n_dir, n)
    batch["magnitude"] = rng.uniform(0, params["max_force"], n)
    rewards = TASK.outcome(batch, *action, NUMPY)["reward"]
    expected = float(TASK.expected_reward(params, *action))
    assert rewards.mean() == pytest.approx(expected, abs=4 * rewards.std() / np.sqrt(n))


def test_finer_grid_never_finds_a_better_action_beyond_the_bound():
    params = _params(4)
    coarse = optimal_preload(TASK, params, grid=(21, 5, 8), refine=1)
    fine = optimal_preload(TASK, params, grid=(81, 17, 29))
    assert fine.value <= coarse.value + coarse.bound + 1e-9


def test_task_is_not_trivial_over_200_tasks():
    """The optimal preload is interior (>= 5 % from both bounds) in >= 80 % of tasks and
    spans at least half of its range."""
    low, high = TASK.config["action"]["preload"]
    margin = 0.05 * (high - low)
    best = np.array(
        [optimal_preload(TASK, _params(seed)).physical["preload"] for seed in range(200)]
    )
    interior = np.mean((best > low + margin) & (best < high - margin))
    assert interior >= 0.8, interior
    assert best.max() - best.min() >= 0.5 * (high - low)


def test_bad_arguments():
    with pytest.raises(ValueError, match=r"grid must be three integers >= 2, got \(1, 5, 5\)"):
        optimal_preload(TASK, _params(0), grid=(1, 5, 5))
    with pytest.raises(ValueError, match="refine must be a non-negative integer, got -1"):
        optimal_preload(TASK, _params(0), refine=-1)
