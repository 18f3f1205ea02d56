"""The Preload task's physics: stiffening by preload, creep under the weight, survival."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from visco_gym.model import planar_grasp_stiffness
from visco_gym.model.backend import NUMPY, SCALAR
from visco_gym.tasks import common
from visco_gym.tasks.preload import RANDOM_SLOTS, PreloadTask
from visco_gym.tasks.rng import uniforms_scalar

TASK = PreloadTask()


def _params(seed: int) -> dict:
    return TASK.sample(uniforms_scalar(seed, 0, RANDOM_SLOTS))


def _survives_directly(params, preload, offset, force, p, psi) -> bool:
    """The survival conditions checked one by one with a full linear solve (independent path)."""
    state = TASK.evaluate(params, preload, offset, force, SCALAR)
    w, mu = params["half_width"], params["friction"]
    pos = np.array([[w, offset], [-w, offset]])
    nrm = np.array([[-1.0, 0.0], [1.0, 0.0]])
    ks = [np.full(2, state[k]) for k in ("K_n", "K_t", "K_m")]
    k = planar_grasp_stiffness(pos, nrm, *ks)
    gravity = np.array([0.0, -params["mass"] * common.GRAVITY, 0.0])
    push = p * np.array([np.cos(psi), np.sin(psi), 0.0])
    d_total = np.linalg.solve(k, gravity + push)
    d_push = np.linalg.solve(k, push)
    if np.hypot(*d_push[:2]) > TASK.config["tolerance"]["translation"]:
        return False
    if abs(d_push[2]) > TASK.config["tolerance"]["rotation"]:
        return False
    radius = 1 / (1 / TASK.config["fingertip_radius"] + params["curvature"])
    g_n = TASK.material.g((preload + params["hold_time"]) / params["gamma"])
    a = (3 * (1 - TASK.material.nu**2) * force * radius / (4 * TASK.material.e_glassy)) ** (
        1 / 3
    ) / np.sqrt(g_n)
    for (x, z), n in zip(pos, nrm, strict=True):
        t = np.array([-n[1], n[0]])
        u = d_total[:2] + d_total[2] * np.array([z, -x])
        normal = force - state["K_n"] * (n @ u)
        if normal < 0 or abs(state["K_t"] * (t @ u)) > mu * normal:
            return False
        if abs(state["K_m"] * d_total[2]) > 3 * np.pi / 16 * mu * a * normal:
            return False
    return True


@given(
    st.integers(0, 10_000),
    st.floats(0, 10),
    st.floats(-0.02, 0.02),
    st.floats(1, 15),
    st.floats(0, 8),
    st.floats(0, 2 * np.pi),
)
def test_survival_interval_equals_direct_checks(seed, preload, offset, force, p, psi):
    params = _params(seed)
    state = TASK.evaluate(params, preload, offset, force, SCALAR, direction=psi)
    inside = state["survival_low"] <= p <= state["survival_high"]
    margin = 1e-6 * max(1.0, abs(p))
    near_edge = min(abs(p - state["survival_low"]), abs(p - state["survival_high"])) < margin
    if not near_edge:
        assert inside == _survives_directly(params, preload, offset, force, p, psi)


def test_longer_preload_stiffens_the_lifted_grasp():
    params = _params(3)
    preload = np.linspace(0.0, 10.0, 21)
    state = TASK.evaluate(params, preload, 0.005, 8.0)
    assert np.all(np.diff(state["K_t"]) > 0) and np.all(np.diff(state["K_m"]) > 0)
    assert np.all(np.diff(state["G2"]) > 0)
    assert np.all(np.diff(state["unit_displacement"]) < 0)  # a perturbation moves it less


def test_object_creeps_under_its_weight_during_the_hold():
    """Centred grasp: the sag is the weight over the summed K_t, growing in time."""
    params = dict(_params(5))
    sag = []
    for hold in np.linspace(0.1, 5.0, 12):
        params["hold_time"] = hold
        state = TASK.evaluate(params, 1.0, 0.0, 8.0, SCALAR)
        assert state["creep_displacement"] == pytest.approx(
            params["mass"] * 9.81 / (2 * state["K_t"]), rel=1e-9
        )
        sag.append(state["creep_displacement"])
    assert np.all(np.diff(sag) > 0) and np.all(np.diff(sag, 2) < 0)  # grows at a falling rate


def test_a_grasp_too_weak_for_the_weight_never_survives():
    params = dict(_params(7), mass=0.5, friction=0.5, magnitude=0.0)
    force = 0.9 * params["mass"] * 9.81 / (2 * params["friction"])  # friction cannot carry it
    out = TASK.outcome(params, 2.0, 0.0, force, SCALAR)
    assert not out["survived"]
    strong = TASK.outcome(params, 2.0, 0.0, 3 * force, SCALAR)
    assert strong["survived"]


def _g1_by_hand(force, offset, half_width, t_n, t_t, gamma) -> float:
    """G1 of two parallel pads from Eq. 21 by hand: det K = 8 K_n K_t (K_t w^2 + K_m)."""
    from visco_gym.model import VHB4910, contact_stiffness

    k_n, k_t, k_m = contact_stiffness(VHB4910, force, t_n, t_t, 0.0, gamma=gamma)
    return float((8 * k_n * k_t * (k_t * half_width**2 + k_m)) ** (1 / 3))


def test_reward_terms_add_up_and_crush_costs_only_beyond_the_limit():
    """Each reward term alone (the others' weights 0) against numbers computed independently."""
    params = dict(_params(11), curvature=0.0)  # flat sides: the contact law of contact_stiffness
    crush = params["crush_force"]
    hold, w, gamma = params["hold_time"], params["half_width"], params["gamma"]
    only = {"metric_weights": [1.0, 0.0, 0.0], "survival": 0.0, "time_cost": 0.0, "crush_cost": 0.0}
    task = PreloadTask(reward=only)
    out = task.outcome(params, 2.0, 0.004, 0.9 * crush, SCALAR)
    assert not out["dropped"]
    ref = task.config["reward"]["reference"]
    g1_ref = _g1_by_hand(ref["force"], ref["offset"], ref["half_width"], 0.0, 0.0, 1.0)
    g1 = _g1_by_hand(0.9 * crush, 0.004, w, 2.0 + hold, hold, gamma)
    assert out["reward"] == pytest.approx(g1 / g1_ref, rel=1e-9)
    timed = PreloadTask(reward={**only, "metric_weights": [0.0, 0.0, 0.0], "time_cost": 0.015})
    assert timed.outcome(params, 2.0, 0.0, 0.9 * crush, SCALAR)["reward"] == pytest.approx(-0.03)
    crushed = PreloadTask(reward={**only, "metric_weights": [0.0, 0.0, 0.0], "crush_cost": 2.0})
    assert crushed.outcome(params, 2.0, 0.0, 0.9 * crush, SCALAR)["reward"] == 0.0
    assert crushed.outcome(params, 2.0, 0.0, 1.2 * crush, SCALAR)["reward"] == pytest.approx(
        -2.0 * 0.2**2
    )
    survive = PreloadTask(reward={**only, "metric_weights": [0.0, 0.0, 0.0], "survival": 1.0})
    out = survive.outcome(params, 2.0, 0.0, 0.9 * crush, SCALAR)
    assert out["reward"] == (1.0 if out["survived"] else 0.0)
    # the default weights: the terms add up to the reward
    full = TASK.outcome(params, 2.0, 0.0, 1.2 * crush, SCALAR)
    total = full["metric"] + full["survival"] - full["time_cost"] - full["crush_cost"]
    assert full["reward"] == pytest.approx(total)


def test_reference_grasp_scores_its_weights():
    ref = TASK.config["reward"]["reference"]
    # the reference is evaluated at first contact under normal load: ages 0
    g1 = _g1_by_hand(ref["force"], ref["offset"], ref["half_width"], 0.0, 0.0, 1.0)
    assert TASK.reference[0] == pytest.approx(g1, rel=1e-12)
    assert common.metric_term(TASK.reference, TASK.reference, (0.3, 0.3, 0.05)) == pytest.approx(
        0.65
    )


@given(st.integers(0, 10_000), st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_scalar_and_array_outcomes_agree(seed, unit):
    params = _params(seed)
    scalar = TASK.transition(params, {}, unit, SCALAR)[4]
    arrays = TASK.transition(
        {k: np.array([v]) for k, v in params.items()}, {}, [np.array([u]) for u in unit], NUMPY
    )[4]
    for key, value in scalar.items():
        assert np.allclose(
            np.asarray(arrays[key], dtype=float).ravel()[0], float(value), rtol=1e-12
        ), key
