"""The Tactile Regrasp task: readings against closed forms, the drift, the insertion, timeline."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import visco_gym  # noqa: F401  (registers the ids)
from tests.strategies import assert_equal_to_rounding, scaled_material
from visco_gym.constants import GRAVITY
from visco_gym.model import Material, grasp_metrics, planar_grasp_stiffness
from visco_gym.model.backend import NUMPY, SCALAR
from visco_gym.model.contact import contact_stiffness, hertz_radius
from visco_gym.model.grasp import planar_entries
from visco_gym.tasks.regrasp import KEEP, LIFT, REGRASP
from visco_gym.tasks.rng import uniforms_scalar
from visco_gym.tasks.tactile import QUANTITIES, ideal_sensor
from visco_gym.tasks.tactile_regrasp import RANDOM_SLOTS, TactileRegraspTask

ENV_ID = "visco_gym/TactileRegraspAnalytic-v0"
TASK = TactileRegraspTask()
VHB = Material.from_dict({"preset": "VHB 4910"})
ELASTIC = Material.elastic(359344.0, VHB.nu, "fingertips 2-3")


def _params(seed: int, task=TASK) -> dict:
    return task.sample(uniforms_scalar(seed, 0, RANDOM_SLOTS))


def _pad_1(params, force, t_n, t_t):
    """``(a, K_n, K_t, K_m)`` of fingertip 1 from the model's public functions."""
    material = scaled_material(VHB, params["stiffness_scale"])
    r_b = params["radius"]
    gamma = params["time_scale"]
    k_n, k_t, k_m = contact_stiffness(material, force, t_n, t_t, t_t, 0.1, r_b, "exact", gamma)
    a = hertz_radius(material, force, 0.1, r_b) / np.sqrt(material.g(t_n / gamma))
    return float(a), float(k_n), float(k_t), float(k_m)


def _grasp_by_hand(params, theta, fraction, t_n, t_t):
    """The grasp's 3x3 stiffness, the contacts and fingertip 1's force, assembled by hand."""
    r, force = params["radius"], params["force"] * fraction
    force_1 = 2.0 * force * math.cos(theta)
    a_1, kn1, kt1, km1 = _pad_1(params, force_1, t_n, t_t)
    kn2, kt2, km2 = (float(k) for k in contact_stiffness(ELASTIC, force, 0, 0, 0, 0.1, r))
    a_2 = float(hertz_radius(ELASTIC, force, 0.1, r))
    pos = np.array(
        [[r, 0.0], [-r * math.cos(theta), -r * math.sin(theta)],
         [-r * math.cos(theta), r * math.sin(theta)]]
    )  # fmt: skip
    nrm = -pos / r
    k_n, k_t, k_m = np.array([kn1, kn2, kn2]), np.array([kt1, kt2, kt2]), np.array([km1, km2, km2])
    k = planar_grasp_stiffness(pos, nrm, k_n, k_t, k_m)
    forces = np.array([force_1, force, force])
    return k, pos, nrm, (k_n, k_t, k_m), forces, np.array([a_1, a_2, a_2])


def _step(env, command, index=None, correction=(0.0, 0.0)):
    return env.step(env.task.unit_action(command, index, correction))


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_readings_equal_their_closed_forms_at_zero_noise(seed):
    """Indentation F_1 / K_n1(t), radius a_1(t) (Hertz, Eq. 14-15), the pad's shear deflection
    under the weight from a direct 3x3 solve, the force 2 F cos(theta), through a regrasp (at
    the hold fraction while it moves), the lift and a hold."""
    env = gym.make(ENV_ID, **ideal_sensor()).unwrapped
    _, info = env.reset(seed=seed)
    params, task = info["task"], env.task
    assert task.move_steps == 2
    first = int(params["initial_index"])
    target = 0 if first > 7 else 14
    dt, h = task.dt, task.config["regrasp"]["hold_fraction"]
    # (command, expected angle index, force fraction, time since the close, since the lift)
    plan = [
        (REGRASP, first, h, dt, None),  # the move's first interval: the old angle, eased
        (KEEP, target, 1.0, 2 * dt, None),  # the move ends: the new angle, full force
        (KEEP, target, 1.0, 3 * dt, None),
        (LIFT, target, 1.0, 3 * dt, 0.0),  # the lift takes no time
        (KEEP, target, 1.0, 4 * dt, dt),  # a hold
    ]
    for command, index, fraction, t, t_t in plan:
        obs, _, _, _, step = _step(env, command, target if command == REGRASP else None)
        theta = float(task.thetas[index])
        k, pos, _, (k_n, _, _), forces, a = _grasp_by_hand(params, theta, fraction, t, t_t or 0.0)
        assert step["theta"] == pytest.approx(theta, rel=1e-12)
        assert step["force_1"] == pytest.approx(forces[0], rel=1e-12)
        assert step["indentation_1"] == pytest.approx(forces[0] / k_n[0], rel=1e-9)
        assert step["radius_1"] == pytest.approx(a[0], rel=1e-9)
        shear = 0.0
        if t_t is not None:
            d = np.linalg.solve(k, [0.0, -params["mass"] * GRAVITY, 0.0])
            # the contact point's displacement along the pad's tangent (0, -1)
            shear = -(d[1] - d[2] * pos[0, 0])
            assert shear > 0  # the object sags
        assert step["shear_1"] == pytest.approx(shear, rel=1e-9, abs=1e-15)
        assert step["time"] == pytest.approx(t, abs=1e-12)
        # the grasp's metrics from the hand-assembled stiffness (fingertips 2-3 eased in a move)
        for name, value in zip(("G1", "G2", "G3"), grasp_metrics(k), strict=True):
            assert step[name] == pytest.approx(float(value), rel=1e-9), name
        newest = task.decode_readings(obs)[0]  # the observation holds them to float32
        assert newest["indentation_1"] == pytest.approx(forces[0] / k_n[0], rel=1e-5)
        assert newest["time"] == pytest.approx(t, abs=1e-9)


def test_the_first_reading_is_in_the_first_observation():
    """The hand has closed when the episode starts: the pad's reading at t = 0 is observed."""
    env = gym.make(ENV_ID, **ideal_sensor()).unwrapped
    obs, info = env.reset(seed=5)
    params = info["task"]
    reading = env.task.decode_readings(obs)
    assert len(reading) == 1 and reading[0]["time"] == pytest.approx(0.0, abs=1e-7)
    theta = float(env.task.thetas[int(params["initial_index"])])
    force_1 = 2.0 * params["force"] * math.cos(theta)
    _, k_n, _, _ = _pad_1(params, force_1, 0.0, 0.0)
    assert reading[0]["indentation_1"] == pytest.approx(force_1 / k_n, rel=1e-5)
    assert params["initial_indentation"] == pytest.approx(force_1 / k_n, rel=1e-12)


def test_sensor_noise_has_the_configured_spread_and_quantum():
    """Readings minus their truth: standard deviation sigma within 5 % (2400 draws give a
    standard error of 1.4 %), mean zero, on the quantum grid."""
    env = gym.make(ENV_ID).unwrapped
    errors = {q: [] for q in ("indentation", "radius", "force")}
    readings = {q: [] for q in errors}
    for seed in range(600):
        _, info = env.reset(seed=seed)
        force = info["task"]["force"]
        for _ in range(4):
            *_, step = _step(env, KEEP)
            force_1 = 2.0 * force * math.cos(step["theta"])
            truth = {
                "indentation": force_1 / step["K_n"],
                "radius": step["contact_radius"],
                "force": force_1,
            }
            for q, value in truth.items():
                errors[q].append(step[f"{q}_1"] - value)
                readings[q].append(step[f"{q}_1"])
    sensor = env.task.config["sensor"]
    for q in errors:
        sigma = math.sqrt(sensor[q]["noise"] ** 2 + sensor[q]["resolution"] ** 2 / 12.0)
        assert np.std(errors[q]) == pytest.approx(sigma, rel=0.05), q
        assert abs(np.mean(errors[q])) < 4 * sigma / math.sqrt(len(errors[q])), q
        quanta = np.asarray(readings[q]) / sensor[q]["resolution"]
        assert np.allclose(quanta, np.round(quanta), atol=1e-6), q
    assert set(QUANTITIES) == {"indentation", "radius", "shear", "force"}


def test_the_hidden_material_is_never_observed():
    """Episodes that differ only in fingertip 1's material start from observations that differ
    only in the reading (touch tells them apart, nothing else does)."""
    soft = gym.make(ENV_ID, **{"hidden.stiffness_scale": 0.5, "hidden.time_scale": 0.25})
    stiff = gym.make(ENV_ID, **{"hidden.stiffness_scale": 2.0, "hidden.time_scale": 4.0})
    width = soft.unwrapped.task.sensor.width
    for seed in range(5):
        a, _ = soft.reset(seed=seed)
        b, _ = stiff.reset(seed=seed)
        assert np.array_equal(a[:5], b[:5]) and np.array_equal(a[5 + width :], b[5 + width :])
        assert not np.array_equal(a[5 : 5 + width], b[5 : 5 + width])


@pytest.mark.parametrize("seed", range(4))
def test_drift_is_the_growth_of_fingertip_1s_indentation(seed):
    """The object drifts toward fingertip 1 as its pad creeps: the drift grows with time under a
    constant force (Eqs. 14, 19: K_n ~ a E(t) falls), faster for a smaller time scale."""
    params = _params(seed)
    index = int(params["initial_index"])
    times = np.linspace(0.0, 10.0, 41)
    _, contacts = TASK.grasp(params, index, 1.0, times, 0.0 * times, NUMPY)
    drift = TASK.drift(params, contacts)
    theta = float(TASK.thetas[index])
    force_1 = 2.0 * params["force"] * math.cos(theta)
    by_hand = [force_1 / _pad_1(params, force_1, t, 0.0)[1] for t in times]
    assert drift == pytest.approx(np.array(by_hand) - by_hand[0], rel=1e-9, abs=1e-15)
    assert drift[0] == pytest.approx(0.0, abs=1e-15)
    assert np.all(np.diff(drift) > 0)
    fast = dict(params, time_scale=params["time_scale"] / 2)
    assert np.all(
        TASK.drift(fast, TASK.grasp(fast, index, 1.0, times, 0 * times)[1])[1:] > drift[1:]
    )


def _insertion_agrees_with_direct_checks(task, seed, index, preload, held, miss, fraction):
    """Whether a press lies in the task's insertion interval exactly when every condition
    holds, checked one by one with a full linear solve of the hand-assembled grasp stiffness;
    returns the direct checks' verdicts ``(clearance, contacts)``."""
    params = _params(seed, task)
    t_t = held + params["transport"]
    t_n = preload + t_t
    terms = task.insertion_terms(params, index, t_n, t_t)
    c_x, c_z = task.best_correction(terms)
    c_x, c_z = float(c_x) + miss[0], float(c_z) + miss[1]
    entries, contacts = task.grasp(params, index, 1.0, t_n, t_t, NUMPY)
    drift = float(task.drift(params, contacts))
    low, high, *_ = task.clearance_interval(params, entries, contacts, (c_x - drift, c_z))
    press = fraction * params["press"]
    inside = float(low) <= press <= float(high)
    theta = float(task.thetas[index])
    k, pos, nrm, (k_n, k_t, k_m), forces, a = _grasp_by_hand(params, theta, 1.0, t_n, t_t)
    psi = params["axis"]
    wrench = np.array([0.0, -params["mass"] * GRAVITY, 0.0])
    wrench += press * np.array([math.cos(psi), math.sin(psi), 0.0])
    d = np.linalg.solve(k, wrench)
    clearance = task.config["placement"]
    fits = abs(drift + d[0] - c_x) <= clearance["translation"]
    fits &= abs(d[1] - c_z) <= clearance["translation"]
    fits &= abs(d[2]) <= clearance["rotation"]
    mu = params["friction"]
    holds = True
    for j in range(3):
        (x, z), (nx, nz) = pos[j], nrm[j]
        ux, uz = d[0] + d[2] * z, d[1] - d[2] * x
        e_n, e_t = nx * ux + nz * uz, nx * uz - nz * ux
        normal = forces[j] - k_n[j] * e_n
        holds &= normal >= 0
        holds &= abs(k_t[j] * e_t) <= mu * normal
        holds &= abs(k_m[j] * d[2]) <= (3 * math.pi / 16) * mu * a[j] * normal
    margin = 1e-9 * max(1.0, press)
    if abs(press - float(low)) > margin and abs(press - float(high)) > margin:
        assert inside == bool(fits and holds)
    return bool(fits), bool(holds)


@given(
    seed=st.integers(0, 10_000),
    index=st.integers(0, 14),
    preload=st.floats(0.0, 5.0),
    held=st.floats(0.0, 2.0),
    miss_x=st.floats(-3e-4, 3e-4),
    miss_z=st.floats(-3e-4, 3e-4),
    fraction=st.floats(0.5, 1.0),
)
@settings(max_examples=60, deadline=None)
def test_insertion_interval_equals_direct_checks(
    seed, index, preload, held, miss_x, miss_z, fraction
):
    """A press lies in the insertion interval exactly when every condition holds, checked one
    by one with a full linear solve of the hand-assembled grasp stiffness (an independent
    path): no separation, no slip, no twist slip, the displacement minus the correction within
    the clearance per axis, the rotation within its tolerance."""
    _insertion_agrees_with_direct_checks(
        TASK, seed, index, preload, held, (miss_x, miss_z), fraction
    )


# Clearances too wide to bind and slippery objects: the contacts decide the insertion (at the
# default clearances they rarely do, so a wrong sign in a slip condition would pass above).
SLIPPERY = TactileRegraspTask(
    placement={"translation": 1.0, "rotation": 3.0}, object={"friction": [0.02, 0.2]}
)


def test_insertion_bounded_by_the_contacts_equals_direct_checks():
    """As above where the contacts alone bound the insertion: for 40 tasks and presses from
    none to twice the planned one, the interval admits exactly the presses under which every
    contact holds (no separation, no slip, no twist slip); most tasks hold under some presses
    and break under others, so each bound of the interval is a contact's condition."""
    mixed = 0
    for seed in range(40):
        rng = np.random.default_rng(seed)
        index = int(rng.integers(0, 15))
        preload, held = rng.uniform(0.0, 5.0), rng.uniform(0.0, 2.0)
        verdicts = [
            _insertion_agrees_with_direct_checks(
                SLIPPERY, seed, index, preload, held, (0.0, 0.0), fraction
            )
            for fraction in np.linspace(0.0, 2.0, 41)
        ]
        assert all(fits for fits, _ in verdicts)  # the clearance never binds here
        holds = [h for _, h in verdicts]
        mixed += any(holds) and not all(holds)
    assert mixed >= 30  # 35 of the 40 when written


@pytest.mark.parametrize("seed", range(6))
def test_success_probability_is_the_share_of_presses_that_succeed(seed):
    """The closed-form expectation over the realized press equals the share of 4000 presses
    whose interval test succeeds (two paths: windows in press fractions, the affine interval)."""
    params = _params(seed)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        index, preload, held = int(rng.integers(0, 15)), rng.uniform(0, 5), rng.uniform(0, 2)
        t_t = held + params["transport"]
        t_n = preload + t_t
        terms = TASK.insertion_terms(params, index, t_n, t_t)
        c_x, c_z = (float(c) + rng.uniform(-1e-4, 1e-4) for c in TASK.best_correction(terms))
        probability = float(TASK.success_probability(terms, c_x, c_z))
        entries, contacts = TASK.grasp(params, index, 1.0, t_n, t_t, NUMPY)
        drift = float(TASK.drift(params, contacts))
        low, high, _, _, holds = TASK.clearance_interval(
            params, entries, contacts, (c_x - drift, c_z)
        )
        spread = TASK.config["insertion"]["spread"]
        presses = (1.0 - spread * (np.arange(4000) + 0.5) / 4000) * params["press"]
        share = float(holds) * np.mean((presses >= low) & (presses <= high))
        assert probability == pytest.approx(share, abs=1e-3)


def test_an_insertion_succeeds_for_the_presses_the_direct_test_admits():
    """The step's outcome: with the episode's realized press fraction replaced by 2000 others
    and the same decision measured again, ``inserted`` is 1 exactly for the presses that the
    direct form of the test admits (:meth:`clearance_interval`: the general survival interval
    with the clearance, another path than the step's windows in press fractions) while the
    grasp holds, and ``expected_success`` is their share that insert; three plans on each of
    six tasks, most of them inserting some of the presses and not others."""
    spread = TASK.config["insertion"]["spread"]
    success = TASK.config["reward"]["success"]
    tol = TASK.config["placement"]["translation"]
    cut = 0
    for seed in range(6):
        params, rng = _params(seed), np.random.default_rng(seed)
        index = int(params["initial_index"])
        for _ in range(3):
            waits, holds = int(rng.integers(0, 8)), int(rng.integers(0, 4))
            t_t = holds * TASK.dt + params["transport"]
            t_n = waits * TASK.dt + t_t
            terms = TASK.insertion_terms(params, index, t_n, t_t)
            # off the best correction along one axis: windows that cut the presses' range
            miss = np.zeros(2)
            miss[rng.integers(0, 2)] = rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 1.5) * tol
            correction = tuple(
                float(c) + m for c, m in zip(TASK.best_correction(terms), miss, strict=True)
            )
            commands = [KEEP] * waits + [LIFT] + [KEEP] * holds
            state = TASK.initial_state(params, SCALAR)
            for command, c in [*((k, (0.0, 0.0)) for k in commands), (LIFT, correction)]:
                unit = TASK.unit_action(command, None, c).tolist()
                decision = TASK.decide(params, state, unit, SCALAR)
                measured = TASK.measure(params, decision, SCALAR)
                state, _, terminated, _, info = TASK.score(params, decision, measured, SCALAR)
            assert terminated and info["preload"] == pytest.approx(waits * TASK.dt)
            c_x, c_z = info["correction_x"], info["correction_z"]
            entries, contacts = TASK.grasp(params, index, 1.0, t_n, t_t, NUMPY)
            drift = float(TASK.drift(params, contacts))
            low, high, _, _, held = TASK.clearance_interval(
                params, entries, contacts, (c_x - drift, c_z)
            )
            fractions = 1.0 - spread * (np.arange(2000) + 0.5) / 2000
            inserted = np.array(
                [
                    TASK.measure({**params, "press_fraction": f}, decision, SCALAR)["inserted"]
                    for f in fractions
                ]
            )
            presses = fractions * params["press"]
            direct = float(held) * ((presses >= float(low)) & (presses <= float(high)))
            clear = np.abs(presses - float(low)) > 1e-9 * presses
            clear &= np.abs(presses - float(high)) > 1e-9 * presses
            assert np.array_equal(inserted[clear], direct[clear])
            assert info["expected_success"] == pytest.approx(success * np.mean(inserted), abs=1e-3)
            assert info["success"] == success * measured["inserted"]
            cut += 0 < np.mean(inserted) < 1
    assert cut >= 10  # 13 of the 18 when written


def test_admitted_fractions_of_a_batch_are_each_episodes():
    """The array path (windows of every episode at once) against the scalar one, episode by
    episode, with presses that move an axis either way and ones that do not move it (b = 0:
    every fraction or none, as the displacement lies inside the clearance or not)."""
    tol = TASK.config["placement"]["translation"]
    rng = np.random.default_rng(3)
    n = 400
    b_x = rng.choice([-1.0, 0.0, 1.0], n) * rng.uniform(0.5, 2.0, n) * tol
    b_z = rng.choice([-1.0, 0.0, 1.0], n) * rng.uniform(0.5, 2.0, n) * tol
    terms = {
        "holds": np.ones(n),
        "f_low": rng.uniform(0.7, 0.9, n),
        "f_high": rng.uniform(0.85, 1.0, n),
        "x_0": rng.uniform(-2.0, 2.0, n) * tol,
        "z_0": rng.uniform(-2.0, 2.0, n) * tol,
        "b_x": b_x,
        "b_z": b_z,
    }
    c_x, c_z = rng.uniform(-0.5, 0.5, n) * tol, rng.uniform(-0.5, 0.5, n) * tol
    # on the clearance's edge exactly, unmoved: (tol - a) / b is 0 / 0 there
    edge = slice(0, 20)
    terms["x_0"][edge], terms["b_x"][edge], c_x[edge] = tol * rng.choice([-1.0, 1.0], 20), 0.0, 0.0
    low, high = TASK.admitted_fractions(terms, c_x, c_z)
    assert not (np.isnan(low).any() or np.isnan(high).any())
    kinds = set()
    for i in range(n):
        one = {key: float(value[i]) for key, value in terms.items()}
        l_i, h_i = TASK.admitted_fractions(one, float(c_x[i]), float(c_z[i]))
        empty = l_i > h_i
        assert (low[i] > high[i]) == empty, i
        if not empty:
            assert (low[i], high[i]) == pytest.approx((l_i, h_i), rel=1e-12, abs=1e-15), i
        kinds.add((np.sign(b_x[i]), empty))
    assert len(kinds) == 6  # each sign of b, with and without an admitted fraction


@pytest.mark.parametrize("seed", range(6))
def test_best_correction_is_the_brute_force_best(seed):
    """The closed-form correction is as good as the best of 201 x 201 corrections."""
    params = _params(seed)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        index, preload = int(rng.integers(0, 15)), rng.uniform(0, 5)
        t_t = params["transport"]
        terms = TASK.insertion_terms(params, index, preload + t_t, t_t)
        c_x, c_z = (float(c) for c in TASK.best_correction(terms))
        best = float(TASK.success_probability(terms, c_x, c_z))
        grid_x = c_x + np.linspace(-1e-3, 1e-3, 201)[:, None]
        grid_z = c_z + np.linspace(-1e-3, 1e-3, 201)[None, :]
        expanded = {key: np.asarray(value)[..., None, None] for key, value in terms.items()}
        brute = TASK.success_probability(expanded, grid_x, grid_z)
        assert best >= brute.max() - 1e-12


def test_timeline_regrasp_lift_hold_insert_and_costs():
    """A regrasp takes its duration (decisions meanwhile are ignored), the lift takes no time,
    holds take an interval, the insertion the transport; every cost in ``info``."""
    env = gym.make(ENV_ID).unwrapped
    _, info = env.reset(seed=11)
    params, task = info["task"], env.task
    first = int(params["initial_index"])
    target = (first + 5) % 15
    cfg_r = task.config["reward"]
    *_, step = _step(env, REGRASP, target)
    assert step["regrasped"] and step["regrasp_cost"] == cfg_r["regrasp_cost"]
    assert step["time_cost"] == pytest.approx(cfg_r["time_cost"] * task.dt)
    *_, step = _step(env, LIFT)  # ignored: the move is under way
    assert not step["lifted"] and step["theta"] == pytest.approx(task.thetas[target])
    *_, step = _step(env, LIFT)
    assert step["lifted"] and step["time_cost"] == 0.0 and step["preload"] == pytest.approx(0.5)
    *_, step = _step(env, KEEP)  # a hold
    assert step["held"] == pytest.approx(task.dt) and step["time_cost"] > 0
    _, reward, terminated, _, step = _step(env, LIFT, None, (1e-4, -2e-4))
    assert terminated
    assert step["time_cost"] == pytest.approx(cfg_r["time_cost"] * params["transport"])
    assert step["correction_x"] == pytest.approx(1e-4, rel=1e-6)
    assert step["correction_z"] == pytest.approx(-2e-4, rel=1e-6)
    assert reward == pytest.approx(step["success"] - step["time_cost"] - step["regrasp_cost"])


def test_lift_and_insertion_are_forced():
    """Keeping forever lifts at ``timing.max_preload`` and inserts at ``timing.max_hold``."""
    env = gym.make(ENV_ID).unwrapped
    env.reset(seed=3)
    task = env.task
    steps, terminated, lifted_at = 0, False, None
    while not terminated:
        *_, terminated, _, step = _step(env, KEEP)
        steps += 1
        if step["lifted"] and lifted_at is None:
            lifted_at = steps
            assert step["preload"] == pytest.approx(task.config["timing"]["max_preload"])
    assert step["held"] == pytest.approx(task.config["timing"]["max_hold"])
    assert steps == task.max_preload_steps + task.max_hold_steps + 2
    assert steps <= task.horizon


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"theta.range": [0.6, 1.6]}, "theta.range"),
        ({"theta.initial": [1.31, 1.4]}, "theta.initial"),
        ({"regrasp.duration": 0.3}, "regrasp.duration"),
        ({"insertion.press": [0.0, 5.0]}, "insertion.press"),
        ({"insertion.spread": 0.0}, "insertion.spread"),
        ({"hidden.time_scale": [-1.0, 2.0]}, "hidden.time_scale"),
        ({"placement.translation": float("nan")}, "placement.translation"),
    ],
)
def test_bad_config_names_the_key_and_value(overrides, message):
    """Bad input is a ValueError naming the parameter, before any episode."""
    with pytest.raises(ValueError, match=message.replace(".", r"\.")):
        gym.make(ENV_ID, **overrides)


def test_bad_action_is_an_error_naming_it():
    """A NaN action is a clear error; an action outside the box is clipped and flagged."""
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be finite"):
        env.step(np.array([np.nan, 0, 0, 0], dtype=np.float32))
    *_, info = env.step(np.array([-3.0, 0, 0, 0], dtype=np.float32))
    assert info["action_clipped"]


def test_contact_law_is_the_grasps_stiffness():
    """The simulated pads' law gives the analytic grasp's stiffnesses at its forces and ages:
    fingertip 1 creeping with the hidden material, fingertips 2-3 elastic."""
    params = _params(21)
    law = TASK.contact_law(params)
    theta = float(TASK.thetas[3])
    _, _, _, (k_n, k_t, k_m), forces, _ = _grasp_by_hand(params, theta, 1.0, 2.5, 1.0)
    got = law(forces[None, :], 2.5, 1.0)
    for mine, expected in zip(got, (k_n, k_t, k_m), strict=True):
        assert mine[0] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("fraction", [1.0, 0.6])
def test_radial_entries_equal_the_contacts_general_entries(fraction):
    """The grasp's written-out stiffness (tactile_regrasp.radial_entries) against
    planar_entries of its three contacts, over the whole grid of angles and a range of ages;
    its two structural zeros are the general sums' rounding."""
    params = _params(4)
    index = np.arange(len(TASK.thetas), dtype=float)[:, None]
    t_n = np.linspace(0.0, 12.0, 7)[None, :]
    t_t = 0.5 * t_n
    entries, contacts = TASK.grasp(params, index, fraction, t_n, t_t, NUMPY)
    general = planar_entries((c[:7] for c in contacts), NUMPY)
    scale = np.maximum(np.abs(general[0]), np.abs(general[3]))  # N/m
    for i, (got, want) in enumerate(zip(entries, general, strict=True)):
        got, want = np.broadcast_arrays(got, want)
        if i in (1, 2):  # K_xz and K_x theta: exactly zero in closed form
            assert np.all(got == 0.0)
            moment = 1.0 if i == 1 else params["radius"]
            assert np.all(np.abs(want) <= 1e-12 * scale * moment)
        else:
            assert np.allclose(got, want, rtol=1e-12, atol=0.0)


def _random_plans(seed: int, n: int) -> tuple:
    """An episode's parameters and ``n`` random grid angles and ages ``(t_n, t_t)`` (s), with
    the generator that drew them."""
    rng = np.random.default_rng(seed)
    index = rng.integers(0, len(TASK.thetas), n).astype(float)
    t_t = rng.uniform(0.0, 4.0, n)
    t_n = t_t + rng.uniform(0.0, 10.0, n)
    return dict(_params(2)), index, t_n, t_t, rng


def test_radial_interval_equals_the_general_survival_interval():
    """The insertion's closed form (tactile_regrasp.radial_interval) against the general
    survival_interval of the same three contacts: arrays over every grid angle, ages and
    press directions, and floats, over bounded, half-open and empty intervals."""
    from visco_gym.tasks import common
    from visco_gym.tasks.tactile_regrasp import radial_interval

    n = 600
    params, index, t_n, t_t, rng = _random_plans(3, n)
    psi = rng.uniform(-math.pi, math.pi, n)
    params["friction"] = rng.uniform(0.05, 1.0, n)  # slippery ones drop it: empty intervals
    tol = TASK.config["placement"]["rotation"]
    weight = params["mass"] * GRAVITY
    entries, contacts = TASK.grasp(params, index, 1.0, t_n, t_t, NUMPY)
    general_entries = planar_entries((c[:7] for c in contacts), NUMPY)
    radial = (contacts[0][0], contacts[1][2], contacts[1][3], contacts[0][4:], contacts[1][4:])

    def general(i):
        pick = (lambda v: v) if i is None else (lambda v: v if np.ndim(v) == 0 else float(v[i]))
        c = tuple(tuple(pick(v) for v in contact) for contact in contacts)
        e = tuple(pick(v) for v in general_entries)
        xp = NUMPY if i is None else SCALAR
        return common.survival_interval(
            e, c, (0.0, -weight, 0.0), (xp.cos(pick(psi)), xp.sin(pick(psi)), 0.0),
            math.inf, tol, xp, total=True, with_holds=True,
        )  # fmt: skip

    def closed(i):
        pick = (lambda v: v) if i is None else (lambda v: v if np.ndim(v) == 0 else float(v[i]))
        r = tuple(pick(v) if not isinstance(v, tuple) else tuple(map(pick, v)) for v in radial)
        xp = NUMPY if i is None else SCALAR
        direction = (xp.cos(pick(psi)), xp.sin(pick(psi)))
        return radial_interval(tuple(map(pick, entries)), r, weight, direction, tol, xp)

    same = assert_equal_to_rounding

    want, got = general(None), closed(None)
    low, high = want[0], want[1]
    feasible = low <= high
    assert 0.05 < feasible.mean() < 0.99 and np.isfinite(high[feasible]).any()
    assert (low[feasible] > 0).any() and 0 < want[4].mean() <= 1
    for k in (0, 1, 4):
        same(want[k], got[k])
    for axis in range(3):
        same(want[2][axis], got[2][axis])  # under the weight
        same(want[3][axis], got[3][axis])  # per newton
    for i in range(0, n, 60):
        one, other = general(i), closed(i)
        for k in (0, 1, 4):
            same(one[k], other[k])


def test_pad_shear_equals_the_general_solve():
    """Fingertip 1's shear reading in closed form (``pad_shear``) against the general planar
    solve of the weight and the pad's deformation, over grid angles, ages, masses and moves
    (fingertips 2-3 pressing with a fraction of the force), on arrays and on floats."""
    from visco_gym.model.grasp import planar_solve
    from visco_gym.tasks import common

    n = 400
    params, index, t_n, t_t, rng = _random_plans(4, n)
    fraction = rng.choice([1.0, 0.6, 1.3], n)
    params["mass"] = rng.uniform(0.05, 1.0, n)
    entries, contacts = TASK.grasp(params, index, fraction, t_n, t_t, NUMPY)
    got = TASK.pad_shear(params, entries, contacts)
    general = planar_entries((c[:7] for c in contacts), NUMPY)
    d_g = planar_solve(general, (0.0, -params["mass"] * GRAVITY, 0.0), xp=NUMPY)
    want = common._deformation(*contacts[0][:4], d_g)[1]
    assert (want > 0).all()  # the object sags: fingertip 1 deflects along +t
    assert_equal_to_rounding(got, want, rtol=1e-12)
    for i in range(0, n, 40):  # one episode's floats
        one = {k: v if np.ndim(v) == 0 else float(v[i]) for k, v in params.items()}
        e, c = TASK.grasp(one, float(index[i]), float(fraction[i]), t_n[i], t_t[i], SCALAR)
        assert math.isclose(TASK.pad_shear(one, e, c, SCALAR), want[i], rel_tol=1e-12)


def test_a_non_finite_correction_is_an_error_and_one_beyond_its_range_its_end():
    """``unit_action`` with a NaN correction returned a NaN action before."""
    task = TactileRegraspTask()
    for axis, correction in (("correction_x", (math.nan, 0.0)), ("correction_z", (0.0, math.inf))):
        with pytest.raises(ValueError, match=f"{axis} must be a finite number"):
            task.unit_action(LIFT, None, correction)
    low, high = task.correction_bounds
    assert task.unit_action(LIFT, None, (2 * high - low, low))[2:].tolist() == [1.0, -1.0]
