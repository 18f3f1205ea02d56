"""The Tactile Regrasp references: brute force, the material fit, the figures of issue 13.

The decision figures over 500 seeded tasks are the benchmark's
(``benchmarks/tactile_references.py``); here fewer tasks with a margin, scored by each
episode's expected return under the true material (the realized press averaged out), which
the environment reports as ``info["expected_success"]``.
"""

from __future__ import annotations

import itertools

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # noqa: F401  (registers the ids)
from visco_gym.model.backend import SCALAR
from visco_gym.optimum import tactile_regrasp as optimum
from visco_gym.policies import tactile_regrasp as policies
from visco_gym.tasks.regrasp import KEEP, LIFT, REGRASP
from visco_gym.tasks.rng import uniforms_scalar
from visco_gym.tasks.tactile import ideal_sensor
from visco_gym.tasks.tactile_regrasp import RANDOM_SLOTS, TactileRegraspTask

pytestmark = pytest.mark.heavy(70)  # seconds under -n 2: run first (tests/conftest.py)

ENV_ID = "visco_gym/TactileRegraspAnalytic-v0"
TASK = TactileRegraspTask()
# a short task whose every action sequence can be enumerated
SMALL = {"theta.grid": 4, "timing.max_preload": 1.0, "timing.max_hold": 0.5}


def _params(seed: int, task=TASK) -> dict:
    return task.sample(uniforms_scalar(seed, 0, RANDOM_SLOTS))


def _best_sequence_value(task, params, state, spent=0.0) -> float:
    """The best expected return over every discrete action sequence from ``state``.

    The task's own timeline (:meth:`decide`) plays every keep, regrasp to each other angle,
    lift, hold and insert; the insertion scores the expectation over the realized press with
    its best correction. No plan search of the references is used.
    """
    if state["lifted"]:
        options = [(KEEP, None), (LIFT, None)]
    elif state["move_left"] > 0:
        options = [(KEEP, None)]
    else:
        here = int(state["theta_index"])
        options = [(KEEP, None), (LIFT, None)]
        options += [(REGRASP, j) for j in range(len(task.thetas)) if j != here]
    best = -np.inf
    for command, index in options:
        decision = task.decide(params, state, task.unit_action(command, index), SCALAR)
        cost = decision["time_cost"] + decision["regrasp_cost"]
        new = decision["state"]
        if decision["insert"]:
            t_t = new["held"] + params["transport"]
            terms = task.insertion_terms(params, new["theta_index"], new["preload"] + t_t, t_t)
            success = float(task.success_probability(terms, *task.best_correction(terms)))
            value = spent - cost + task.config["reward"]["success"] * success
        else:
            value = _best_sequence_value(task, params, dict(new), spent - cost)
        best = max(best, value)
    return best


@pytest.mark.parametrize("seed", [0, 4, 9])
def test_clairvoyant_plan_is_the_best_of_every_action_sequence(seed):
    """On a short task, the plan search equals the best of every discrete action sequence:
    regrasps at any decision, two regrasps, holds (the plan-sufficiency argument, checked)."""
    task = TactileRegraspTask(**SMALL)
    params = _params(seed, task)
    for s, gamma in ((0.5, 0.25), (1.0, 1.0), (2.0, 4.0)):
        pinned = optimum.with_material(task, params, s, gamma)
        plan = optimum.clairvoyant_plan(task, pinned)
        brute = _best_sequence_value(task, pinned, task.initial_state(pinned, SCALAR))
        assert plan.value == pytest.approx(brute, abs=1e-9)


def _expected_return(env, policy, obs) -> tuple[float, dict]:
    """Play a reset episode to its end; its return with the success replaced by its expectation
    over the press (the costs summed here, not by the library), and the last step's info."""
    total = 0.0
    while True:
        obs, _, terminated, _, step = env.step(policy.act(obs))
        total -= step["time_cost"] + step["regrasp_cost"]
        if terminated:
            return total + step["expected_success"], step


@pytest.mark.parametrize("time_cost", [0.05, 0.0])
def test_clairvoyant_plan_replayed_in_the_environment_returns_its_value(time_cost):
    """The clairvoyant policy played through the environment earns, in expectation over the
    press, exactly its plan's value, and lifts within the forced limit: no plan the timeline
    does not allow. Free waiting (``time_cost`` 0) and a short limit make late lifts tempting."""
    overrides = {"reward.time_cost": time_cost, "timing.max_preload": 0.75}
    env = gym.make(ENV_ID, **overrides).unwrapped
    task = env.task
    for seed in range(8):
        obs, info = env.reset(seed=seed)
        policy = policies.Clairvoyant()
        policy.reset(env, obs, info)
        plan = policy._plan
        moved = plan.index != int(info["task"]["initial_index"])
        assert plan.lift_step <= max(task.max_preload_steps, task.move_steps * moved)
        total, step = _expected_return(env, policy, obs)
        assert total == pytest.approx(plan.value, abs=1e-9)
        assert step["preload"] == pytest.approx(plan.lift_step * task.dt)


@pytest.mark.parametrize("seed", [0, 7, 11])
def test_clairvoyant_plan_is_the_brute_force_optimum_on_pinned_materials(seed):
    """The default task: the plan's value is what replaying it gives, and no plan on the
    grid of every angle, preload and hold with 41 x 41 corrections around each does better."""
    params = _params(seed)
    for s, gamma in ((0.5, 0.25), (1.0, 1.0), (2.0, 4.0)):
        pinned = optimum.with_material(TASK, params, s, gamma)
        plan = optimum.clairvoyant_plan(TASK, pinned)
        replay = TASK.plan_value(
            pinned, plan.index, plan.lift_step * TASK.dt, plan.hold_steps * TASK.dt, plan.correction
        )
        assert float(replay) == pytest.approx(plan.value, abs=1e-12)
        j = np.arange(15)[:, None, None]
        k = np.arange(TASK.max_preload_steps + TASK.move_steps + 1)[None, :, None]
        h = np.arange(TASK.max_hold_steps + 1)[None, None, :]
        moved = j != int(pinned["initial_index"])
        feasible = (k >= TASK.move_steps * moved) & (k <= TASK.max_preload_steps + 0 * h)
        values = TASK.plan_value(pinned, j, k * TASK.dt, h * TASK.dt)
        assert plan.value >= np.where(feasible, values, -np.inf).max() - 1e-12


@pytest.mark.parametrize("seed", [3, 8])
def test_blind_plan_is_the_brute_force_optimum_over_the_prior(seed):
    """The blind plan against every plan with 61 x 61 corrections over the prior's span, the
    prior integrated on a finer quadrature (9 x 7 nodes) than the search's: within 0.01 (the
    prior-averaged success is piecewise linear in the correction, the grids differ)."""
    params = optimum.observed_part(_params(seed))
    plan = optimum.blind_plan(TASK, params)
    s, g, w = optimum.prior_nodes(TASK, (9, 7))
    first = int(params["initial_index"])
    cfg_r = TASK.config["reward"]

    def averaged(index, k, h, c_x, c_z):
        candidates = optimum.with_material(TASK, params, s, g)
        t_t = h * TASK.dt + params["transport"]
        terms = TASK.insertion_terms(candidates, index, k * TASK.dt + t_t, t_t)
        expanded = {key: np.asarray(v)[:, None, None] for key, v in terms.items()}
        success = TASK.success_probability(expanded, c_x, c_z)
        cost = cfg_r["time_cost"] * ((k + h) * TASK.dt + params["transport"])
        return np.einsum("nxz,n->xz", success, w) - cost - cfg_r["regrasp_cost"] * (index != first)

    grid = np.linspace(-3e-3, 3e-3, 61)
    brute = -np.inf
    for index, k, h in itertools.product(range(15), range(TASK.max_preload_steps + 1), (0, 2)):
        if index != first and k < TASK.move_steps:
            continue
        brute = max(brute, float(averaged(index, k, h, grid[:, None], grid[None, :]).max()))
    mine = averaged(plan.index, plan.lift_step, plan.hold_steps, *plan.correction).item()
    assert mine >= brute - 0.01
    assert mine == pytest.approx(plan.value, abs=0.01)  # its own quadrature vs the finer one


def test_the_blind_plan_is_cached_across_sensors_and_not_across_configs():
    """The policies' cache: an entry per config and observed quantities, the sensor left out
    (it does not enter the blind plan); an entry is the plan computed afresh."""
    params = _params(4)  # hidden entries too: the key takes the observed ones only
    plan = optimum.cached_blind_plan(TASK, params)
    assert plan == optimum.blind_plan(TASK, optimum.observed_part(params))
    ideal = TactileRegraspTask(ideal_sensor())
    assert optimum.cached_blind_plan(ideal, {**params, "time_scale": 3.0}) is plan
    dearer = TactileRegraspTask({"reward.regrasp_cost": 0.5})
    other = optimum.cached_blind_plan(dearer, params)
    assert other is not plan and other == optimum.blind_plan(dearer, optimum.observed_part(params))
    assert optimum.cached_blind_plan(TASK, _params(5)) is not plan  # another episode


def test_prior_cache_keeps_its_newest_entries():
    from visco_gym.tasks import tactile

    cache, calls = {}, []

    def compute(i):
        calls.append(i)
        return i

    for i in range(tactile.PRIOR_CACHE_SIZE + 1):
        tactile.prior_cached(cache, TASK, {"x": float(i)}, (7, 5), lambda i=i: compute(i))
    assert len(cache) == tactile.PRIOR_CACHE_SIZE and len(calls) == tactile.PRIOR_CACHE_SIZE + 1
    assert tactile.prior_cached(cache, TASK, {"x": 1.0}, (7, 5), lambda: compute(-1)) == 1
    assert tactile.prior_cached(cache, TASK, {"x": 0.0}, (7, 5), lambda: compute(-2)) == -2
    assert tactile.prior_cached(cache, TASK, {"x": 1.0}, (5, 5), lambda: compute(-3)) == -3


@pytest.mark.parametrize("seed", range(10))
def test_the_fit_recovers_the_time_scale_within_1_percent_from_the_first_readings(seed):
    """Zero noise: the readings at t = 0 and t = Δ give the time scale and stiffness to 1 %."""
    env = gym.make(ENV_ID, **ideal_sensor()).unwrapped
    obs, info = env.reset(seed=seed)
    task = env.task
    policy = policies.EstimateThenAct()
    policy.reset(env, obs, info)
    obs, *_ = env.step(policy.act(obs))  # waits one interval: the time scale is not known yet
    policy.act(obs)
    assert [r["time"] for r in policy.readings] == [0.0, task.dt]
    s_hat, g_hat = policy.estimates[0]
    assert g_hat == pytest.approx(info["task"]["time_scale"], rel=0.01)
    assert s_hat == pytest.approx(info["task"]["stiffness_scale"], rel=0.01)
    # the first reading alone gives the stiffness, not the time scale (the prior's median)
    s_one, g_one = optimum.fit_material(task, policy.observed, policy.readings[:1])
    assert s_one == pytest.approx(info["task"]["stiffness_scale"], rel=0.01)
    assert g_one == pytest.approx(1.0)


def _expected_returns(config: dict, seeds) -> dict:
    """Each reference's and heuristic's expected return per task (the realized press averaged)."""
    env = gym.make(ENV_ID, **config).unwrapped
    task = env.task
    roster = {**policies.references(task), **{p.name: p for p in policies.baselines(task)}}
    out = {name: [] for name in roster}
    for seed in seeds:
        for name, policy in roster.items():
            obs, info = env.reset(seed=seed)
            policy.reset(env, obs, info)
            out[name].append(_expected_return(env, policy, obs)[0])
    return {name: float(np.mean(values)) for name, values in out.items()}


@pytest.fixture(scope="module")
def figures():
    """Expected returns over the same 40 seeded tasks, at the default and at zero noise."""
    seeds = range(5000, 5040)
    return _expected_returns({}, seeds), _expected_returns(ideal_sensor(), seeds)


def test_touch_and_regrasping_are_worth_their_margins(figures):
    """Value of touch >= 15 % and never-regrasp >= 10 % below the clairvoyant, with margins
    for 40 tasks (500 tasks: the benchmark): >= 20 % and >= 7 %."""
    default, _ = figures
    clair = default["clairvoyant"]
    assert (clair - default["blind"]) / clair >= 0.20
    assert (clair - default["never-regrasp"]) / clair >= 0.07


def test_every_heuristic_is_at_least_10_percent_below_the_clairvoyant(figures):
    default, _ = figures
    clair = default["clairvoyant"]
    for name in ("nominal-model", "drift-as-read"):
        assert (clair - default[name]) / clair >= 0.12, name


def test_estimate_then_act_recovers_the_value_of_touch(figures):
    """>= 50 % at the default noise, >= 90 % at zero noise (margins for 40 tasks)."""
    for figures_at, goal in zip(figures, (0.60, 0.90), strict=True):
        touch = figures_at["clairvoyant"] - figures_at["blind"]
        assert (figures_at["estimate_then_act"] - figures_at["blind"]) / touch >= goal
    assert figures[0]["clairvoyant"] == pytest.approx(figures[1]["clairvoyant"])


def test_touch_is_worthless_when_the_material_is_known():
    """Hidden ranges pinned to one material: the blind plan is the clairvoyant's."""
    task = TactileRegraspTask(**{"hidden.stiffness_scale": 0.8, "hidden.time_scale": 0.5})
    for seed in range(3):
        params = _params(seed, task)
        blind = optimum.blind_plan(task, optimum.observed_part(params))
        clair = optimum.clairvoyant_plan(task, params)
        assert blind.value == pytest.approx(clair.value, abs=2e-3)


@pytest.mark.parametrize("seed", [0, 4, 9])
def test_the_teacher_waits_once_then_earns_the_best_of_every_action_sequence(seed):
    """The privileged teacher of imitation (estimate-then-act told the material) keeps at the
    first decision, then earns in the environment exactly the best of every discrete action
    sequence from there; its weights count the entries each state makes matter."""
    env = gym.make(ENV_ID, **SMALL).unwrapped
    task = env.task
    env.reset(seed=seed)
    params = env.params
    action, weight = policies.teacher(task, params, env.state)
    assert task.command_of(float(action[0])) == KEEP and weight.tolist() == [1, 1, 0, 0]
    first = task.decide(params, dict(env.state), action, SCALAR)
    brute = _best_sequence_value(
        task, params, dict(first["state"]), -(first["time_cost"] + first["regrasp_cost"])
    )
    total = 0.0
    while True:
        state = dict(env.state)
        action, weight = policies.teacher(task, params, state)
        if state["move_left"] > 0:
            expected_weight = [0, 0, 0, 0]
        elif state["lifted"]:
            expected_weight = [1, 0, 1, 1]
        else:
            expected_weight = [1, 1, 0, 0]
        assert weight.tolist() == expected_weight
        _, _, terminated, _, step = env.step(action)
        total -= step["time_cost"] + step["regrasp_cost"]
        if terminated:
            break
    assert total + step["expected_success"] == pytest.approx(brute, abs=1e-9)
