"""Tactile Regrasp in PyBullet against its twin: the readings and the insertions (issue 14).

The simulation reads fingertip 1 (its pad's normal joint, tangential deflection, contact force
and the model's radius at the simulated force) at the task's ages: the scene freezes the
contacts' clocks through the phases the task treats as instantaneous. The drift in the hand is
the simulation's own (fingertip 1's mount follows its pad's creep), and the physical insertion
(the press pushed on the object, its displacement in the hand against the clearance) must reach
the twin's verdict.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # noqa: F401  (registers the ids)
from visco_gym.envs.agreement import (
    held_to_the_end,
    optimum_outcomes,
    paired_steps,
    placement_edge,
    reading_errors,
    zero_noise,
    zero_noise_episodes,
)
from visco_gym.policies import OptimalPolicy

pytestmark = pytest.mark.heavy(100)  # seconds under -n 2: run first (tests/conftest.py)

TASKS = 200
TWIN = gym.make("visco_gym/TactileRegraspAnalytic-v0").unwrapped.task
FIELDS = TWIN.sensor.fields[:-1]
ZERO_NOISE = zero_noise(TWIN)
KEEP, LIFT = -1.0, 1.0


@pytest.fixture(scope="module")
def random_episodes():
    """Every step's ``info`` of 200 seeded tasks with random actions, in both environments."""
    return zero_noise_episodes("TactileRegrasp-v0", "TactileRegraspAnalytic-v0", TASKS)


def test_readings_match_the_twin_at_zero_noise(random_episodes):
    """Every reading within 5 % of the twin's (measured: 3.1 % at worst, median 0.09 %) on every
    task (all 200 hold the sphere to the insertion), zero shear before the lift in both, at the
    same times. Before the scene solved PyBullet's constraints to convergence, fingertip 1's
    pad crept over the sphere and six tasks read a shear up to 19 % off."""
    held = [steps for steps in random_episodes if held_to_the_end(steps)]
    assert len(held) >= 0.95 * TASKS
    worst = dict.fromkeys(FIELDS, 0.0)
    for steps in held:
        for sim_info, twin_info in steps:
            assert sim_info["time"] == pytest.approx(twin_info["time"], abs=1e-9)
        for field, error, s, t in reading_errors(steps, FIELDS):
            assert error <= (0.05 if t != 0.0 else 0.0), (field, s, t)
            worst[field] = max(worst[field], error)
    assert min(worst.values()) > 0.0  # the simulation is not the twin's arithmetic


def test_the_first_reading_is_the_simulated_close():
    """The observation at reset reads the grasp the simulation closed (the twin's closed form
    within 1 %, not equal to it)."""
    sim = gym.make("visco_gym/TactileRegrasp-v0", **ZERO_NOISE)
    twin = gym.make("visco_gym/TactileRegraspAnalytic-v0", **ZERO_NOISE)
    for seed in range(5):
        a, _ = sim.reset(seed=seed)
        b, _ = twin.reset(seed=seed)
        first = slice(5, 5 + len(TWIN.sensor.fields))  # the newest reading
        assert a[first] == pytest.approx(b[first], abs=0.01)
        assert not np.array_equal(a[first], b[first])
    sim.close()


def test_insertions_agree_with_the_twin_on_the_clairvoyant_plans():
    """The clairvoyant's insertions (the twin inserts 77 % of them, the simulation 78.5 %) reach
    the twin's verdict in the simulation on >= 90 % of 200 tasks (measured 197), with the
    default sensor; where they differ the realized press lies within 10 % of an edge of the
    press fractions the twin admits (measured: outside it by at most 1.1 % of its width)."""
    same = twin_inserted = 0
    outcomes = optimum_outcomes("TactileRegrasp-v0", "TactileRegraspAnalytic-v0", TASKS)
    for seed, (a, b) in enumerate(outcomes):  # one plan, both played
        same += bool(a["survived"]) == bool(b["survived"])
        twin_inserted += bool(b["survived"])
        if a["survived"] != b["survived"]:
            assert placement_edge(b) < 0.1, f"task {seed}"
    assert twin_inserted >= 0.7 * TASKS  # the comparison is of insertions that can succeed
    assert same >= 0.9 * TASKS, f"{same} of {TASKS}"


def test_a_wrong_correction_misses_the_fixture_in_the_simulation():
    """The clearance is physical: the clairvoyant's plan inserts, the same plan with its
    correction moved by two clearances along x misses (on tasks the twin inserts)."""
    sim = gym.make("visco_gym/TactileRegrasp-v0")
    twin = gym.make("visco_gym/TactileRegraspAnalytic-v0")
    shift = 2.0 * TWIN.config["placement"]["translation"]
    low, high = TWIN.correction_bounds
    checked = 0
    for seed in range(20):
        steps = paired_steps(sim, twin, seed, OptimalPolicy())
        if not (steps[-1][0]["survived"] and steps[-1][1]["survived"]):
            continue
        actions = _replay_actions(twin, seed)
        unit_shift = 2.0 * shift / (high - low)
        actions[-1][2] = np.float32(actions[-1][2] + unit_shift)
        sim.reset(seed=seed)
        for action in actions:
            info = sim.step(action)[4]
        assert not info["survived"], f"task {seed}"
        checked += 1
        if checked == 3:
            break
    sim.close()
    assert checked == 3


def _replay_actions(twin, seed: int) -> list:
    """The clairvoyant's actions on task ``seed`` in the twin."""
    policy = OptimalPolicy()
    obs, info = twin.reset(seed=seed)
    policy.reset(twin.unwrapped, obs, info)
    actions = []
    while True:
        action = np.array(policy.act(obs), dtype=np.float32)
        actions.append(action)
        obs, _, terminated, _, _ = twin.step(action)
        if terminated:
            return actions


def test_fingertip_1_creeps_and_the_object_drifts_toward_it_in_the_simulation():
    """Waiting deepens fingertip 1's indentation and the object drifts toward it by as much
    (the drift is the simulation's: fingertip 1's mount holds, its pad creeps), faster for a
    pad with a shorter creep time scale; after the lift the shear grows as the pad creeps."""
    growth = {}
    for name, scale in (("fast", 0.25), ("slow", 4.0)):
        env = gym.make(
            "visco_gym/TactileRegrasp-v0", **ZERO_NOISE, **{"hidden.time_scale": [scale, scale]}
        )
        env.reset(seed=3)
        keep = np.array([KEEP, 0.0, 0.0, 0.0], dtype=np.float32)
        infos = [env.step(keep)[4] for _ in range(4)]
        depths = [i["indentation_1"] for i in infos]
        drifts = [i["drift"] for i in infos]
        assert np.all(np.diff(depths) > 0) and np.all(np.diff(drifts) > 0), name
        assert np.diff(drifts) == pytest.approx(np.diff(depths), rel=0.02, abs=1e-7)
        lifted = [env.step(np.array([LIFT, 0.0, 0.0, 0.0], dtype=np.float32))[4]]
        lifted += [env.step(keep)[4] for _ in range(3)]
        shear = [i["shear_1"] for i in lifted]
        assert shear[0] > 0 and np.all(np.diff(shear) > 0), name
        growth[name] = depths[-1] / depths[0]
        env.close()
    assert growth["fast"] > growth["slow"] > 1.0
