"""The Tactile Preload task: readings against their closed forms, the placement, the timeline."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import visco_gym  # noqa: F401  (registers the ids)
from tests.strategies import assert_equal_to_rounding, scaled_material
from visco_gym.constants import GRAVITY
from visco_gym.model import Material, planar_grasp_stiffness
from visco_gym.model.backend import NUMPY, SCALAR
from visco_gym.model.contact import contact_stiffness, hertz_radius
from visco_gym.tasks.rng import uniforms_scalar
from visco_gym.tasks.tactile import PREPARED_READINGS, QUANTITIES, ideal_sensor
from visco_gym.tasks.tactile_preload import RANDOM_SLOTS, TactilePreloadTask

ENV_ID = "visco_gym/TactilePreloadAnalytic-v0"
TASK = TactilePreloadTask()
VHB = Material.from_dict({"preset": "VHB 4910"})


def _params(seed: int, task=TASK) -> dict:
    return task.sample(uniforms_scalar(seed, 0, RANDOM_SLOTS))


def _by_hand(params, force, t_n, t_t):
    """``(a, K_n, K_t)`` from the model's public functions (an independent path)."""
    material = scaled_material(VHB, params["stiffness_scale"])
    r_b = math.inf if params["curvature"] == 0 else 1.0 / params["curvature"]
    k_n, k_t, _ = contact_stiffness(
        material, force, t_n, t_t, t_t, 0.1, r_b, "exact", params["time_scale"]
    )
    g_n = material.g(t_n / params["time_scale"])
    a = hertz_radius(material, force, 0.1, r_b) / np.sqrt(g_n)
    return float(a), float(k_n), float(k_t)


def _unit(task, command, transport=1.0, correction=0.0, offset=0.0, force=6.0):
    return task.unit_action(command, transport, correction, offset, force)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_readings_equal_their_closed_forms_at_zero_noise(seed):
    """Indentation F / K_n(t), radius a(t), shear W / sum K_t(t) (the issue's closed forms)."""
    env = gym.make(ENV_ID, **ideal_sensor()).unwrapped
    _, info = env.reset(seed=seed)
    params, task = info["task"], env.task
    plan = ["close", "wait", "wait", "lift", "hold", "carry"]
    t, lifted_at = 0.0, None
    for what in plan:
        command = 1.0 if what in ("lift", "carry") else -1.0
        obs, _, terminated, _, step = env.step(_unit(task, command, transport=0.8, force=6.0))
        if what == "wait" or what == "hold":
            t += task.dt
        if what == "lift":
            lifted_at = t
        if what == "carry":
            t += step["transport_time"]  # 0.8 s through the float32 action
        force = step["force"]  # 6 N through the float32 action
        t_t = 0.0 if lifted_at is None else t - lifted_at
        a, k_n, k_t = _by_hand(params, force, t, t_t)
        weight = params["mass"] * GRAVITY
        shear = 0.0 if lifted_at is None else weight / (2.0 * k_t)
        for pad in (1, 2):
            assert step[f"indentation_{pad}"] == pytest.approx(force / k_n, rel=1e-9)
            assert step[f"radius_{pad}"] == pytest.approx(a, rel=1e-9)
            assert step[f"shear_{pad}"] == pytest.approx(shear, rel=1e-9, abs=1e-15)
            assert step[f"force_{pad}"] == pytest.approx(force, rel=1e-12)
        assert step["time"] == pytest.approx(t, abs=1e-12)
        assert step["transport_time"] == pytest.approx(0.8 if what == "carry" else 0.0, rel=1e-6)
        newest = task.decode_readings(obs)[0]  # the observation holds them to float32
        assert newest["indentation_1"] == pytest.approx(force / k_n, rel=1e-5)
        assert newest["radius_2"] == pytest.approx(a, rel=1e-5)
        on_grid = what != "carry"  # readings before the carry come on the control grid
        assert newest["time"] == pytest.approx(t, abs=1e-9 if on_grid else 2e-6)
    assert terminated


def test_sensor_noise_has_the_configured_spread_and_quantum():
    """Readings minus their truth: standard deviation sigma (within 5 %: 3200 draws give a
    standard error of 1.25 %), mean zero, on the quantum grid."""
    env = gym.make(ENV_ID).unwrapped
    task = env.task
    errors = {q: [] for q in QUANTITIES}
    readings = {q: [] for q in QUANTITIES}
    for seed in range(400):
        env.reset(seed=seed)
        for command in (-1.0, -1.0, -1.0, -1.0):
            *_, info = env.step(_unit(task, command))
            truth = {
                "indentation": info["force"] / info["K_n"],
                "radius": info["contact_radius"],
                "shear": 0.0,
                "force": info["force"],
            }
            for q in QUANTITIES:
                for pad in (1, 2):
                    errors[q].append(info[f"{q}_{pad}"] - truth[q])
                    readings[q].append(info[f"{q}_{pad}"])
    sensor = task.config["sensor"]
    for q in QUANTITIES:
        sigma = math.sqrt(sensor[q]["noise"] ** 2 + sensor[q]["resolution"] ** 2 / 12.0)
        assert np.std(errors[q]) == pytest.approx(sigma, rel=0.05), q
        assert abs(np.mean(errors[q])) < 4 * sigma / math.sqrt(len(errors[q])), q
        quanta = np.asarray(readings[q]) / sensor[q]["resolution"]
        assert np.allclose(quanta, np.round(quanta), atol=1e-6), q


@pytest.mark.parametrize(
    "overrides",
    [{}, {"sensor.radius.resolution": 0.0, "sensor.force.noise": 0.0}, ideal_sensor()],
    ids=["default", "partly-quantized-and-noisy", "ideal"],
)
def test_prepared_noise_is_the_noise_a_reading_draws(overrides):
    """A single environment prepares the noise of its episodes' first readings in one numpy
    pass (``prepare_episodes``, ``Sensor.prepare``); a reading then takes its deviates from
    there. A prepared sensor reads what an unprepared one does (whose readings draw their
    deviates one reading at a time, ``normals_scalar``) at every tick, within the prepared
    readings and beyond them, for episodes prepared and not; a noiseless sensor reads the
    true values."""
    task, unprepared = TactilePreloadTask(**overrides), TactilePreloadTask(**overrides)
    episodes = [_params(seed, task) for seed in range(6)]
    task.prepare_episodes(episodes[:4])  # the last two episodes are not prepared
    true = [1.1e-4, 1.2e-4, 2.1e-3, 2.2e-3, 3.1e-5, 3.2e-5, 5.1, 5.2]  # READING_FIELDS
    noise = {q: task.config["sensor"][q]["noise"] for q in QUANTITIES}
    for params in episodes:
        for tick in range(PREPARED_READINGS + 3):
            reading = task.sensor.read(true, params, float(tick), SCALAR)
            expected = unprepared.sensor.read(true, params, float(tick), SCALAR)
            assert reading == pytest.approx(expected, rel=1e-12, abs=0.0), (tick, reading)
            if not any(noise.values()):
                assert reading == true
            else:  # the noise is there: a reading differs from the truth
                assert reading != true


def test_the_hidden_material_is_never_observed():
    """Episodes that differ only in the pads' material start from the same observation."""
    soft = gym.make(ENV_ID, **{"hidden.stiffness_scale": 0.5, "hidden.time_scale": 0.25})
    stiff = gym.make(ENV_ID, **{"hidden.stiffness_scale": 2.0, "hidden.time_scale": 4.0})
    for seed in range(5):
        a, info_a = soft.reset(seed=seed)
        b, info_b = stiff.reset(seed=seed)
        assert np.array_equal(a, b)
        assert info_a["task"]["stiffness_scale"] != info_b["task"]["stiffness_scale"]
        close = _unit(soft.unwrapped.task, -1.0)
        a, *_ = soft.step(close)
        b, *_ = stiff.step(close)
        assert not np.array_equal(a, b)  # what the pads read differs: touch tells them apart


@given(
    seed=st.integers(0, 10_000),
    t_p=st.floats(0.0, 10.0),
    transport=st.floats(0.3, 3.0),
    miss=st.floats(-3e-4, 3e-4),
    offset=st.floats(-0.02, 0.02),
    force=st.floats(1.0, 15.0),
    load=st.floats(0.0, 1.0),
)
def test_placement_interval_equals_direct_checks(seed, t_p, transport, miss, offset, force, load):
    """A load lies in the placement interval exactly when every condition holds, checked one by
    one with a full linear solve of the grasp stiffness (an independent path). The correction
    misses the sag by at most 0.3 mm, and the load spans the first newton, so that both
    outcomes occur."""
    params = _params(seed)
    t_n, t_t = t_p + transport, transport
    sag = TASK.placement(params, offset, force, t_n, t_t, transport, 0.0)["sag"]
    correction = sag + miss
    test = TASK.placement(params, offset, force, t_n, t_t, transport, correction)
    inside = test["placement_low"] <= load <= test["placement_high"]
    a, k_n, k_t = _by_hand(params, force, t_n, t_t)
    k_m = (
        (16.0 / 3.0)
        * a**3
        * (
            scaled_material(VHB, params["stiffness_scale"]).e_glassy
            * float(VHB.g(t_t / params["time_scale"]))
        )
        / (2 * (1 + VHB.nu))
    )
    w, mu = params["half_width"], params["friction"]
    pos = np.array([[w, offset], [-w, offset]])
    nrm = np.array([[-1.0, 0.0], [1.0, 0.0]])
    k = planar_grasp_stiffness(pos, nrm, np.full(2, k_n), np.full(2, k_t), np.full(2, k_m))
    psi = params["direction"]
    wrench = np.array([0.0, -params["mass"] * GRAVITY, 0.0])
    wrench += load * np.array([np.cos(psi), np.sin(psi), 0.0])
    d = np.linalg.solve(k, wrench)
    clearance = TASK.config["placement"]
    ok = abs(d[0]) <= clearance["translation"]
    ok &= abs(d[1] + correction) <= clearance["translation"]
    ok &= abs(d[2]) <= clearance["rotation"]
    for (x, z), (nx, _) in zip(pos, nrm, strict=True):
        ux, uz = d[0] + d[2] * z, d[1] - d[2] * x
        normal = force - k_n * nx * ux
        ok &= normal >= 0
        ok &= abs(k_t * nx * uz) <= mu * normal
        ok &= abs(k_m * d[2]) <= (3 * math.pi / 16) * mu * a * normal
    margin = 1e-9 * max(1.0, abs(load))
    if abs(load - test["placement_low"]) > margin and abs(load - test["placement_high"]) > margin:
        assert bool(inside) == bool(ok)


@pytest.mark.parametrize("seed", range(6))
def test_best_correction_is_the_brute_force_best(seed):
    """The closed-form correction is as good as the best of 3001 corrections, for any plan."""
    params = _params(seed)
    rng = np.random.default_rng(seed)
    for _ in range(4):
        offset, force = rng.uniform(-0.02, 0.02), rng.uniform(2.0, 15.0)
        t_p, transport = rng.uniform(0.0, 5.0), rng.uniform(0.3, 3.0)
        best = TASK.plan_value(params, offset, force, t_p, transport)
        grid = np.linspace(0.0, 0.003, 3001)
        brute = TASK.plan_value(params, offset, force, t_p, transport, grid)
        assert best >= brute.max() - 1e-12
        assert best <= brute.max() + 2e-3  # the grid is within 1 um of the optimum


@pytest.mark.parametrize("seed", range(5))
def test_expected_success_is_the_share_of_realized_loads_that_succeed(seed):
    """``info["expected_success"]`` at the carry equals the share of 2000 realized loads (the
    episode's load fraction replaced, the same decision measured again) whose placement
    succeeds; the reward uses the episode's own draw."""
    from visco_gym.model.backend import SCALAR

    params = _params(seed)
    rng = np.random.default_rng(seed)
    spread = TASK.config["transport"]["spread"]
    for _ in range(3):
        offset, force = rng.uniform(-0.01, 0.01), rng.uniform(4.0, 12.0)
        waits, transport = int(rng.integers(0, 8)), rng.uniform(0.5, 2.5)
        t_p = waits * TASK.dt
        best = TASK.placement(params, offset, force, t_p + transport, transport, transport)
        miss = rng.choice([-1.0, 1.0]) * rng.uniform(1e-4, 3e-4)  # off the best: shares below 1
        commands = [0.0] + [-1.0] * waits + [1.0]  # the close, the waits, the lift
        state = TASK.initial_state(params, SCALAR)
        units = [
            _unit(TASK, c, transport, float(best["correction"]) + miss, offset, force)
            for c in [*commands, 1.0]
        ]
        for unit in units:
            decision = TASK.decide(params, state, unit.tolist(), SCALAR)
            measured = TASK.measure(params, decision, SCALAR)
            state, _, terminated, _, info = TASK.score(params, decision, measured, SCALAR)
        assert terminated and info["preload"] == pytest.approx(t_p)
        fractions = 1.0 - spread * (np.arange(2000) + 0.5) / 2000
        placed = [
            TASK.measure({**params, "load_fraction": f}, decision, SCALAR)["placed"]
            for f in fractions
        ]
        assert info["expected_success"] == pytest.approx(np.mean(placed), abs=1e-3)
        assert info["success"] == TASK.config["reward"]["success"] * measured["placed"]


def test_the_sag_creeps_faster_on_faster_pads_and_scales_with_the_stiffness():
    """Sag at the placement: grows with the transport time, faster for a smaller time scale;
    proportional to s^(-2/3) (K_t ~ a S ~ s^(-1/3) s)."""
    params = _params(3)
    times = np.linspace(0.3, 3.0, 10)

    def sag(s, gamma, transport):
        p = {**params, "stiffness_scale": s, "time_scale": gamma}
        return TASK.placement(p, 0.0, 6.0, 1.0 + transport, transport, transport, 0.0)["sag"]

    fast, slow = sag(1.0, 0.25, times), sag(1.0, 4.0, times)
    assert np.all(np.diff(fast) > 0) and np.all(np.diff(slow) > 0)
    assert fast[-1] / fast[0] > slow[-1] / slow[0]
    assert sag(2.0, 1.0, times) / sag(1.0, 1.0, times) == pytest.approx(
        np.full(10, 2.0 ** (-2.0 / 3.0)), rel=1e-9
    )


def test_timeline_costs_and_forced_lift_and_carry():
    """Waits and holds cost c_t Δ, the carry c_t T; the lift is forced after max_preload,
    the carry after max_hold; the rewards sum to the terms."""
    env = gym.make(ENV_ID, **{"timing.max_preload": 1.0, "timing.max_hold": 0.5}).unwrapped
    task = env.task
    env.reset(seed=4)
    c_t, dt = task.config["reward"]["time_cost"], task.dt
    rewards, infos = [], []
    terminated = False
    while not terminated:  # never asks to go: everything is forced
        _, r, terminated, _, info = env.step(_unit(task, -1.0, transport=1.2))
        rewards.append(r)
        infos.append(info)
    waits, holds = round(1.0 / dt), round(0.5 / dt)
    assert len(infos) == 1 + waits + 1 + holds + 1  # close, waits, lift, holds, carry
    assert infos[-1]["preload"] == pytest.approx(1.0)
    assert infos[-1]["held"] == pytest.approx(0.5)
    assert infos[-1]["transport_time"] == pytest.approx(1.2, rel=1e-6)
    for info in infos[1 : 1 + waits]:
        assert info["time_cost"] == pytest.approx(c_t * dt)
    assert infos[1 + waits]["time_cost"] == 0.0  # the lift takes no time
    assert infos[-1]["time_cost"] == pytest.approx(c_t * 1.2, rel=1e-6)
    assert sum(rewards) == pytest.approx(
        sum(i["success"] - i["time_cost"] - i["crush_cost"] for i in infos)
    )


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("sensor.indentation.noise", -1e-5),
        ("sensor.history", 0),
        ("hidden.time_scale", [0.0, 4.0]),
        ("placement.translation", 0.0),
        ("action.transport_time", [0.0, 3.0]),
    ],
)
def test_bad_config_is_an_error_naming_the_key(key, value):
    with pytest.raises(ValueError, match=key.split(".")[-1]):
        gym.make(ENV_ID, **{key: value})


@pytest.mark.parametrize("tol_z", [None, math.inf, 5e-4])
@pytest.mark.parametrize("with_holds", [False, True])
def test_mirror_pads_interval_equals_the_general_survival_interval(tol_z, with_holds):
    """The placement's closed form against the general solve of the same two pads.

    :func:`~visco_gym.tasks.common.mirror_pads_interval` writes out K^-1 and the contact
    forces of :func:`~visco_gym.tasks.common.two_finger_contacts`; the general
    :func:`~visco_gym.tasks.common.survival_interval` solves the 3x3 system: the two must
    agree to rounding, on arrays and on floats, over grasps whose intervals are feasible,
    empty, bounded and half-open.
    """
    from visco_gym.model.backend import NUMPY, SCALAR
    from visco_gym.model.grasp import planar_entries
    from visco_gym.tasks import common

    rng = np.random.default_rng(7)
    n = 400
    k_n = 10.0 ** rng.uniform(3, 4.5, n)
    k_t = k_n * rng.uniform(0.2, 1.0, n)
    k_m = 10.0 ** rng.uniform(-5, -3, n)
    force, mu, a = rng.uniform(0.5, 15.0, n), rng.uniform(0.3, 1.2, n), rng.uniform(1e-3, 8e-3, n)
    w, x = rng.uniform(0.01, 0.05, n), rng.uniform(-0.02, 0.02, n)
    weight = rng.uniform(0.5, 5.0, n)
    psi = rng.uniform(-math.pi, math.pi, n)
    planned = -0.5 * weight / k_t * rng.uniform(0.95, 1.05, n)  # a correction near the sag
    tol_t, tol_r = 2e-4, 0.05

    def general(i, xp):
        pick = (lambda v: v) if i is None else (lambda v: float(v[i]))
        contacts = common.two_finger_contacts(
            pick(w), pick(x), pick(k_n), pick(k_t), pick(k_m), pick(force), pick(mu), pick(a)
        )
        entries = planar_entries((c[:7] for c in contacts), xp)
        c, s = (np.cos(psi), np.sin(psi)) if i is None else (math.cos(psi[i]), math.sin(psi[i]))
        return common.survival_interval(
            entries,
            contacts,
            (0.0, -pick(weight), 0.0),
            (c, s, 0.0),
            tol_t,
            tol_r,
            xp,
            total=True,
            planned_z=pick(planned),
            tol_z=tol_z,
            with_holds=with_holds,
        )

    def closed(i, xp):
        pick = (lambda v: v) if i is None else (lambda v: float(v[i]))
        pad = tuple(pick(v) for v in (k_n, k_t, k_m, force, mu, a))
        c, s = (np.cos(psi), np.sin(psi)) if i is None else (math.cos(psi[i]), math.sin(psi[i]))
        return common.mirror_pads_interval(
            pad,
            pick(w),
            pick(x),
            pick(weight),
            (c, s),
            tol_t,
            tol_r,
            xp,
            planned_z=pick(planned),
            tol_z=tol_z,
            with_holds=with_holds,
        )

    same = assert_equal_to_rounding

    want, got = general(None, NUMPY), closed(None, NUMPY)
    assert len(want) == len(got)
    low, high = want[0], want[1]
    # the draws cover every kind of interval
    feasible = low <= high
    assert 0.1 < feasible.mean() < 0.95
    assert np.isfinite(high[feasible]).any() and (low[feasible] > 0).any()
    for u, v in zip(want[:2], got[:2], strict=True):
        same(u, v)
    for axis in range(3):
        same(want[2][axis] + 0 * k_n, got[2][axis] + 0 * k_n)  # d_g
        same(want[3][axis], got[3][axis])  # d_1
    if with_holds:
        assert np.array_equal(want[4], got[4]) and 0 < want[4].mean() < 1
    for i in range(0, n, 40):  # one grasp at a time, on floats
        one, other = general(i, SCALAR), closed(i, SCALAR)
        for u, v in zip(one[:2], other[:2], strict=True):
            same(u, v)
        same(one[3], other[3])
        same(np.asarray(got[0])[i], other[0])  # the batch's bound is the one grasp's


def test_readings_map_onto_the_sensor_range_and_saturate_beyond_it():
    """A reading maps ``[0, full scale] -> [-1, 1]`` linearly, its time ``[-interval,
    time_span] -> [-1, 1]``; beyond the range it saturates at -1 or 1 (a sensor's clipping),
    for one episode (floats) and for a batch (arrays), the two bitwise alike."""
    sensor = TASK.sensor
    fields = sensor.fields[:-1]
    full = np.array([sensor.scales[field.rsplit("_", 1)[0]] for field in fields])
    fractions = np.array([-0.5, 0.0, 0.1, 0.5, 0.9, 1.0, 1.5, 3.0])
    span = sensor.time_span + sensor.interval
    times = -sensor.interval + span * fractions
    expected = np.clip(2.0 * fractions - 1.0, -1.0, 1.0)
    rows = []
    for fraction, t, want in zip(fractions, times, expected, strict=True):
        got = sensor.normalized(list(fraction * full), float(t), SCALAR)
        assert len(got) == len(sensor.fields)
        assert got == pytest.approx([want] * len(got), abs=1e-12)
        assert all(-1.0 <= entry <= 1.0 for entry in got)
        rows.append(got)
    batch = sensor.normalized(fractions[None, :] * full[:, None], times, NUMPY)
    assert np.array_equal(batch, np.array(rows))


@pytest.mark.parametrize("size", [7, 9])
def test_a_reading_of_the_wrong_size_is_an_error_naming_the_fields(size):
    """The sensor reads one value per field (its history's layout): a true list of another
    length is a ValueError naming the fields and the length, for one episode and a batch
    alike (it was cut to the shorter silently, or misread by the fields after it)."""
    params = TASK.sample(uniforms_scalar(0, 0, RANDOM_SLOTS))
    for true, xp in (([1e-4] * size, SCALAR), ([np.full(3, 1e-4)] * size, NUMPY)):
        with pytest.raises(ValueError, match=rf"reading field .*indentation_1.*got {size}"):
            TASK.sensor.read(true, params, 0.0, xp)


def test_decoding_a_wrong_observation_and_a_non_finite_decision_are_errors():
    """``decode_readings`` of an observation that is not one environment's (a batch, a short
    one) or not finite named the observation only by an IndexError or a float conversion
    before; ``unit_action`` of a NaN returned a NaN action. A value beyond its range still maps
    to the range's end (the environment clips it the same way), exactly."""
    task = TactilePreloadTask()
    obs, _ = gym.make("visco_gym/TactilePreloadAnalytic-v0").reset(seed=0)
    for bad in (obs[:10], np.stack([obs, obs])):
        with pytest.raises(ValueError, match=r"observation must be one environment's .* shape"):
            task.decode_readings(bad)
    with pytest.raises(ValueError, match="observation must be finite"):
        task.decode_readings(np.where(np.arange(obs.size) == 5, np.nan, obs))
    assert task.decode_readings(obs) == []  # before the first step: no reading
    for name in ("transport_time", "correction", "offset", "force"):
        with pytest.raises(ValueError, match=f"{name} must be a finite number, got nan"):
            task.unit_action(1.0, **{name: math.nan})
    with pytest.raises(ValueError, match="command must be a finite number, got inf"):
        task.unit_action(math.inf)
    high = task.config["action"]["transport_time"][1]
    assert task.unit_action(1.0, transport_time=10 * high)[1] == 1.0
    assert task.unit_action(1.0, transport_time=high)[1] == 1.0
