"""The Tactile Preload references: brute force, the material fit, the figures of issue 13.

The decision figures over 500 seeded tasks are the benchmark's
(``benchmarks/tactile_references.py``); here fewer tasks with a margin.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # noqa: F401  (registers the ids)
from visco_gym.evaluation import compare_references
from visco_gym.optimum import tactile_preload as optimum
from visco_gym.tasks.rng import uniforms_scalar
from visco_gym.tasks.tactile import ideal_sensor, prior_nodes
from visco_gym.tasks.tactile_preload import RANDOM_SLOTS, TactilePreloadTask

pytestmark = pytest.mark.heavy(100)  # seconds under -n 2: run first (tests/conftest.py)

ENV_ID = "visco_gym/TactilePreloadAnalytic-v0"
TASK = TactilePreloadTask()


def _params(seed: int) -> dict:
    return TASK.sample(uniforms_scalar(seed, 0, RANDOM_SLOTS))


def _brute_force(params, steps, offsets, forces, times, corrections=None):
    """Plan values on a fine grid by direct broadcasting (no search code of the references)."""
    k = np.asarray(steps)[:, None, None, None] * TASK.dt
    x = np.asarray(offsets)[None, :, None, None]
    f = np.asarray(forces)[None, None, :, None]
    t = np.asarray(times)[None, None, None, :]
    if corrections is None:
        return TASK.plan_value(params, x, f, k, t)
    c = np.asarray(corrections)
    return TASK.plan_value(params, x[..., None], f[..., None], k[..., None], t[..., None], c)


def _fine_grid_best(params) -> float:
    """The best plan value on a fine brute-force grid: every preload step, 9 offsets, 57
    forces, 91 transport times (each plan with its best correction)."""
    return float(
        _brute_force(
            params,
            np.arange(TASK.max_preload_steps + 1),
            np.linspace(-0.02, 0.02, 9),
            np.linspace(1.0, 15.0, 57),
            np.linspace(0.3, 3.0, 91),
        ).max()
    )


@pytest.mark.parametrize("seed", [3_000_027, 3_000_038])
def test_clairvoyant_plan_is_the_brute_force_optimum_where_it_lies_on_a_kink(seed):
    """Two default tasks (of the references' seeds) whose best plan lies on a kink of the
    survival probability: a gradient refinement alone stopped 1.2e-3 and 3.8e-3 below the
    brute-force grid's best; the pattern search reaches it within 1e-3 (6e-4 on 40 tasks)."""
    params = _params(seed)
    plan = optimum.clairvoyant_plan(TASK, params)
    best = _fine_grid_best(params)
    assert plan.value >= best - 1e-3, (plan, best)


@pytest.mark.parametrize("seed", [0, 7, 11])
def test_clairvoyant_plan_is_the_brute_force_optimum_on_pinned_materials(seed):
    params = _params(seed)
    for s, gamma in ((0.5, 0.25), (1.0, 1.0), (2.0, 4.0)):
        pinned = {**params, "stiffness_scale": s, "time_scale": gamma}
        plan = optimum.clairvoyant_plan(TASK, pinned)
        value = TASK.plan_value(
            pinned,
            plan.offset,
            plan.force,
            plan.preload_steps * TASK.dt,
            plan.transport_time,
            plan.correction,
        )
        assert float(value) == pytest.approx(plan.value, abs=1e-9)  # the plan is what it says
        best = _fine_grid_best(pinned)
        assert plan.value >= best - 2e-3, (s, gamma, plan, best)


@pytest.mark.parametrize("seed", [3, 8])
def test_blind_plan_is_the_brute_force_optimum_over_the_prior(seed):
    """Against a brute-force grid on Monte Carlo draws of the prior (not its quadrature)."""
    params = _params(seed)
    blind = optimum.blind_plan(TASK, params)
    rng = np.random.default_rng(seed)
    (s_lo, s_hi), (g_lo, g_hi) = (
        TASK.config["hidden"][k] for k in ("stiffness_scale", "time_scale")
    )
    n = 160
    s = np.exp(rng.uniform(np.log(s_lo), np.log(s_hi), n))
    g = np.exp(rng.uniform(np.log(g_lo), np.log(g_hi), n))
    draws = optimum.with_material(optimum.observed_part(params), s, g)

    def mean_value(offset, force, steps, transport, correction):
        return float(
            np.mean(TASK.plan_value(draws, offset, force, steps * TASK.dt, transport, correction))
        )

    ours = mean_value(
        blind.offset, blind.force, blind.preload_steps, blind.transport_time, blind.correction
    )
    best = -np.inf
    m = lambda v: np.asarray(v)[(...,) + (None,) * 5]  # noqa: E731  (draws lead)
    for steps in range(0, TASK.max_preload_steps + 1, 4):
        values = TASK.plan_value(
            {k: m(v) if np.ndim(v) else v for k, v in draws.items()},
            np.linspace(-0.02, 0.02, 3)[:, None, None, None],
            np.linspace(2.0, 15.0, 7)[None, :, None, None],
            steps * TASK.dt,
            np.geomspace(0.3, 3.0, 12)[None, None, :, None],
            np.linspace(0.0, 0.003, 31)[None, None, None, :],
        )
        best = max(best, float(values.mean(axis=0).max()))
    assert ours >= best - 0.02, (blind, ours, best)


@pytest.mark.parametrize("seed", [3_000_005, 3_000_008])
def test_blind_plan_is_the_brute_force_optimum_of_its_prior_average(seed):
    """The blind plan's own objective (the prior's quadrature) on a fine grid near its preload
    step: two default tasks where a finer grid beat the search before 0.13.17 by 2.1e-2 and
    7.0e-3, and 3 starts with the pattern search by 4.9e-3 and 7.0e-3."""
    params = _params(seed)
    blind = optimum.blind_plan(TASK, params)
    s, g, w = prior_nodes(TASK)
    lead = (slice(None),) + (None,) * 4
    materials = optimum.with_material(optimum.observed_part(params), s[lead], g[lead])
    best = -np.inf
    for steps in range(max(blind.preload_steps - 2, 0), blind.preload_steps + 3):
        values = TASK.plan_value(
            materials,
            np.linspace(-0.02, 0.02, 9)[:, None, None, None],
            np.linspace(1.0, 15.0, 22)[None, :, None, None],
            steps * TASK.dt,
            np.geomspace(0.3, 3.0, 25)[None, None, :, None],
            np.linspace(*TASK.action_bounds["correction"], 31)[None, None, None, :],
        )
        best = max(best, float(np.tensordot(w, values, axes=1).max()))
    assert blind.value >= best - 2e-3, (blind, best)


@pytest.mark.parametrize("seed", range(10))
def test_the_fit_recovers_the_time_scale_within_1_percent_from_the_first_readings(seed):
    """Zero noise: the readings at t = 0 and t = Δ give the time scale and stiffness to 1 %."""
    env = gym.make(ENV_ID, **ideal_sensor()).unwrapped
    _, info = env.reset(seed=seed)
    task, force = env.task, 8.0
    readings = []
    for _ in range(2):  # the close (a reading at t = 0), one wait (at t = Δ)
        obs, *_ = env.step(task.unit_action(-1.0, force=force))
        readings.append({**task.decode_readings(obs)[0], "lifted_for": -1.0})
    assert [r["time"] for r in readings] == [0.0, task.dt]
    observed = optimum.observed_part(info["task"])
    s_hat, g_hat = optimum.fit_material(task, observed, force, readings)
    assert g_hat == pytest.approx(info["task"]["time_scale"], rel=0.01)
    assert s_hat == pytest.approx(info["task"]["stiffness_scale"], rel=0.01)
    # the first reading alone gives the stiffness, not the time scale (the prior's median)
    s_one, g_one = optimum.fit_material(task, observed, force, readings[:1])
    assert s_one == pytest.approx(info["task"]["stiffness_scale"], rel=0.01)
    assert g_one == pytest.approx(1.0)


@pytest.fixture(scope="module")
def figures():
    """The references over the same 24 seeded tasks, at the default and at zero noise.

    In this process: the two share each task's prior analysis (its cache leaves the sensor
    out), which workers of their own would compute twice (the workers' path:
    :func:`test_references_command_prints_one_json_object`)."""
    default = compare_references(ENV_ID, 24, seed=5000)
    ideal = compare_references(ENV_ID, 24, seed=5000, config=ideal_sensor())
    return default, ideal


def test_touch_is_worth_at_least_15_percent_of_the_clairvoyant_return(figures):
    default, _ = figures
    # 24 fixed tasks: the 15 % plus a margin of 5 points (500 tasks: the benchmark)
    assert default["value_of_touch"] >= 0.20


def test_blind_and_every_heuristic_are_at_least_10_percent_below_the_clairvoyant(figures):
    default, _ = figures
    for name, below in default["below_clairvoyant"].items():
        if name != "estimate_then_act":
            assert below >= 0.12, (name, below)


def test_estimate_then_act_recovers_the_value_of_touch(figures):
    """>= 50 % at the default noise, >= 90 % at zero noise (with a margin for 24 tasks)."""
    default, ideal = figures
    assert default["estimate_then_act_recovered"] >= 0.60
    assert ideal["estimate_then_act_recovered"] >= 0.90
    assert ideal["clairvoyant"] == pytest.approx(default["clairvoyant"])  # noise changes no plan


def test_touch_is_worthless_when_the_material_is_known():
    """Hidden ranges pinned to one material: the blind plan is the clairvoyant's."""
    pinned = {"hidden.stiffness_scale": 0.8, "hidden.time_scale": 0.5}
    summary = compare_references(ENV_ID, 4, seed=77, config=pinned)
    assert summary["blind"] == pytest.approx(summary["clairvoyant"], abs=5e-3)
    assert summary["value_of_touch"] == pytest.approx(0.0, abs=5e-3)


def test_references_command_prints_one_json_object(capsys):
    """The issue's contract: clairvoyant, blind, estimate_then_act, value_of_touch, heuristics.

    Played by two workers (Ray's), it prints what this process computes serially."""
    import json

    from visco_gym.cli import main

    argv = ["references", "--env", ENV_ID, "--episodes", "3", "--seed", "11", "--json"]
    code = main([*argv, "--workers", "2"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("clairvoyant", "blind", "estimate_then_act", "value_of_touch", "heuristics"):
        assert key in out
    assert set(out["heuristics"]) == {
        "no-preload",
        "longest-preload",
        "sag-compensated",
        "creep-settled",
    }
    direct = compare_references(ENV_ID, 3, seed=11)
    assert out["clairvoyant"] == pytest.approx(direct["clairvoyant"])
    assert out["value_of_touch"] == pytest.approx(
        (direct["clairvoyant"] - direct["blind"]) / direct["clairvoyant"]
    )
    direct.pop("episodes_detail")  # what the command leaves out
    assert out == json.loads(json.dumps(direct))  # the workers' figures are the serial ones


def test_references_command_refuses_a_task_without_hidden_quantities(capsys):
    from visco_gym.cli import main

    with pytest.raises(SystemExit) as stop:  # a one-line error and status 2, no traceback
        main(["references", "--env", "visco_gym/PreloadAnalytic-v0", "--episodes", "3"])
    assert stop.value.code == 2
    assert "no clairvoyant and blind references" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--seed", "-1"], "argument --seed: must be an integer in [0, 2**64 - 1], got -1"),
        (  # the tasks' seeds --seed, --seed + 1, ... must all lie below 2**64
            ["--seed", str(2**64 - 2), "--episodes", "3"],
            f"--seed must be an integer in [0, 2**64 - 3] (the 3 seeds --seed, --seed + 1, ... "
            f"lie below 2**64), got {2**64 - 2}",
        ),
    ],
)
def test_references_command_names_a_bad_seed(argv, message, capsys):
    """Before, a negative seed reached Gymnasium's own exception (a traceback) and one near
    2**64 wrapped onto small seeds' tasks; now a one-line error and status 2."""
    from visco_gym.cli import main

    with pytest.raises(SystemExit) as stop:
        main(
            ["references", "--env", "visco_gym/TactilePreloadAnalytic-v0", "--episodes", "2", *argv]
        )
    assert stop.value.code == 2
    assert message in capsys.readouterr().err
