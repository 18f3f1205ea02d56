"""The Regrasp task's survival test against direct checks, and the weight on the fingertips."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from visco_gym.model import planar_grasp_stiffness
from visco_gym.model.backend import SCALAR
from visco_gym.tasks import common
from visco_gym.tasks.regrasp import RANDOM_SLOTS, RegraspTask
from visco_gym.tasks.rng import uniforms_scalar

# Loose displacement tolerances and little friction: the contact conditions (separation, slip,
# twist) bound the survived magnitudes, not the tolerances (which do with the defaults).
TASK = RegraspTask(tolerance={"translation": 1.0, "rotation": 3.0}, object={"friction": 0.3})


def _params(seed: int) -> dict:
    return TASK.sample(uniforms_scalar(seed, 0, RANDOM_SLOTS))


def _contact_forces(params, t, t_lifted, theta, fraction, push):
    """Each fingertip's normal force (N) and deformation under weight + push, by a full solve.

    Positions, normals and stiffness are the task's contacts; the grasp matrix comes from the
    model's public ``planar_grasp_stiffness`` and the displacement from ``np.linalg.solve``.
    """
    _, contacts = TASK.contacts(params, t, t_lifted, theta, fraction, SCALAR)
    pos = np.array([[c[0], c[1]] for c in contacts])
    nrm = np.array([[c[2], c[3]] for c in contacts])
    k_n, k_t, k_m = (np.array([c[i] for c in contacts]) for i in (4, 5, 6))
    k = planar_grasp_stiffness(pos, nrm, k_n, k_t, k_m)
    gravity = np.array([0.0, -params["mass"] * common.GRAVITY, 0.0])
    d = np.linalg.solve(k, gravity + push)
    out = []
    for (x, z), n, c in zip(pos, nrm, contacts, strict=True):
        t = np.array([-n[1], n[0]])
        u = d[:2] + d[2] * np.array([z, -x])
        out.append((c[7] - c[4] * (n @ u), c[5] * (t @ u), c[6] * d[2], c))
    return out, np.linalg.solve(k, push)


def _survives_directly(params, t, t_lifted, theta, fraction, p, psi) -> bool:
    push = p * np.array([np.cos(psi), np.sin(psi), 0.0])
    forces, d_push = _contact_forces(params, t, t_lifted, theta, fraction, push)
    tolerance = TASK.config["tolerance"]
    if np.hypot(*d_push[:2]) > tolerance["translation"] or abs(d_push[2]) > tolerance["rotation"]:
        return False
    for normal, tangential, torsion, c in forces:
        mu, a = c[8], c[9]
        if normal < 0 or abs(tangential) > mu * normal:
            return False
        if abs(torsion) > 3 * np.pi / 16 * mu * a * normal:
            return False
    return True


@given(
    st.integers(0, 10_000),
    st.floats(0.25, 6.0),
    st.floats(0.0, 4.0),
    st.integers(0, 14),
    st.sampled_from([1.0, 0.3]),
    st.floats(0, 8),
    st.floats(0, 2 * np.pi),
)
def test_survival_interval_equals_direct_checks(seed, t, lifted_for, index, fraction, p, psi):
    """Fingertips 2-3 press along oblique normals: every condition is checked on its own."""
    params = _params(seed)
    theta = float(TASK.thetas[index])
    entries, contacts = TASK.contacts(params, t + lifted_for, lifted_for, theta, fraction, SCALAR)
    test = TASK.survival(params, entries, contacts, SCALAR, direction=psi)
    inside = test["survival_low"] <= p <= test["survival_high"]
    margin = 1e-6 * max(1.0, p)
    if min(abs(p - test["survival_low"]), abs(p - test["survival_high"])) > margin:
        assert inside == _survives_directly(
            params, t + lifted_for, lifted_for, theta, fraction, p, psi
        )


def test_the_weight_presses_the_lower_fingertip_and_relieves_the_upper():
    """Lifted, the sphere's weight adds normal force on fingertip 2 (below the equator) and
    takes it from fingertip 3 (above); fingertip 1 (at the equator) is barely changed."""
    for seed in range(10):
        params = _params(seed)
        forces, _ = _contact_forces(params, 2.0, 1.0, float(TASK.thetas[7]), 1.0, np.zeros(3))
        pressed = [normal - c[7] for normal, _, _, c in forces]
        weight = params["mass"] * common.GRAVITY
        assert pressed[1] > 0.05 * weight and pressed[2] < -0.05 * weight
        assert abs(pressed[0]) < abs(pressed[1])


def test_survived_magnitudes_are_the_interval_on_a_grid():
    """On a grid of magnitudes, in every direction, for lifted grasps at several angles: the
    magnitudes the direct checks survive are exactly the task's survived interval."""
    magnitudes = np.linspace(0.0, 12.0, 241)
    bounded = 0  # cases whose survived interval ends inside the grid: the edge is tested
    for seed in range(4):
        params = _params(seed)
        for index in (2, 7, 12):
            theta = float(TASK.thetas[index])
            entries, contacts = TASK.contacts(params, 3.0, 1.5, theta, 1.0, SCALAR)
            for psi in np.linspace(0.0, 2 * np.pi, 8, endpoint=False):
                test = TASK.survival(params, entries, contacts, SCALAR, direction=float(psi))
                low, high = test["survival_low"], test["survival_high"]
                bounded += low <= 0.0 < high < 12.0
                for p in magnitudes:
                    if min(abs(p - low), abs(p - high)) < 1e-6:
                        continue
                    direct = _survives_directly(params, 3.0, 1.5, theta, 1.0, p, psi)
                    assert direct == (low <= p <= high), (seed, index, psi, p, low, high)
    assert bounded >= 48, bounded  # of 96
