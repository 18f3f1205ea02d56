"""Tactile Preload in PyBullet against its twin: the readings and the placements (issue 14).

The readings of the simulation (pad deflections, contact forces, the model's radius at the
simulated force) must be the twin's closed forms at zero noise, at the same ages: the scene
freezes the contacts' clocks through the phases the task treats as instantaneous. And the
physical placement test (the load pushed on the object, the displacement in the hand against
the clearance) must reach the twin's verdict.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # noqa: F401  (registers the ids)
from visco_gym.envs.agreement import (
    held_to_the_end,
    optimum_outcomes,
    placement_edge,
    reading_errors,
    zero_noise,
    zero_noise_episodes,
)

pytestmark = pytest.mark.heavy(55)  # seconds under -n 2: run first (tests/conftest.py)

TASKS = 200
TWIN = gym.make("visco_gym/TactilePreloadAnalytic-v0").unwrapped.task
FIELDS = TWIN.sensor.fields[:-1]
ZERO_NOISE = zero_noise(TWIN)


@pytest.fixture(scope="module")
def random_episodes():
    """Every step's ``info`` of 200 seeded tasks with random actions, in both environments."""
    return zero_noise_episodes("TactilePreload-v0", "TactilePreloadAnalytic-v0", TASKS)


def test_readings_match_the_twin_at_zero_noise(random_episodes):
    """Every reading within 5 % of the twin's (measured: 2.8 % at worst) wherever both hold the
    object to the placement (187 of 200 tasks; a grasp that slips in the simulation reads what
    the twin's quasi-static model cannot), zero shear before the lift in both, at the same
    times."""
    held = [steps for steps in random_episodes if held_to_the_end(steps)]
    assert len(held) >= 0.85 * TASKS
    worst = 0.0
    for steps in held:
        for sim_info, twin_info in steps:
            assert sim_info["time"] == pytest.approx(twin_info["time"], abs=1e-9)
        for field, error, s, t in reading_errors(steps, FIELDS):
            assert error <= (0.05 if t != 0.0 else 0.0), (field, s, t)
            worst = max(worst, error)
    assert worst > 0.0  # the simulation is not the twin's arithmetic


def test_drops_agree_with_the_twin(random_episodes):
    """Where the twin's grasp cannot carry the weight the simulated object falls, and the other
    way round: the same verdict on >= 97 % of the tasks (measured 100 %, 13 drops in each)."""
    same = [bool(e[-1][0]["dropped"]) == bool(e[-1][1]["dropped"]) for e in random_episodes]
    drops = sum(bool(e[-1][1]["dropped"]) for e in random_episodes)
    assert np.mean(same) >= 0.97 and drops >= 5


def test_survival_agrees_with_the_twin_on_the_optimal_placements():
    """The optimum's placements (the twin places every one) survive in the simulation on >= 90 %
    of 200 tasks (measured 97.5 %: the five that fail lie within 10 % of an edge of the loads
    the twin admits), with the default sensor."""
    same = twin_survived = 0
    outcomes = optimum_outcomes("TactilePreload-v0", "TactilePreloadAnalytic-v0", TASKS)
    for seed, (a, b) in enumerate(outcomes):  # one plan, both played
        same += bool(a["survived"]) == bool(b["survived"])
        twin_survived += bool(b["survived"])
        if a["survived"] != b["survived"]:  # a verdict on the edge of the admitted loads
            assert placement_edge(b) < 0.1, f"task {seed}"
    assert twin_survived >= 0.9 * TASKS  # the comparison is of placements that can succeed
    assert same >= 0.9 * TASKS, f"{same} of {TASKS}"


def test_a_longer_preload_reads_a_deeper_softer_contact_in_the_simulation():
    """The creep is the simulation's own: waiting deepens the indentation and widens the
    contact, and a pad with a shorter creep time scale creeps faster (closed forms aside)."""
    fast, slow = {"hidden.time_scale": 0.25}, {"hidden.time_scale": 4.0}
    growth = {}
    for name, override in (("fast", fast), ("slow", slow)):
        env = gym.make("visco_gym/TactilePreload-v0", **ZERO_NOISE, **override)
        env.reset(seed=3)
        wait = np.array([-1.0, 0.0, 0.0, 0.0, 0.0], dtype=np.float32)
        first = env.step(wait)[4]
        infos = [env.step(wait)[4] for _ in range(4)]
        depths = [first["indentation_1"], *(i["indentation_1"] for i in infos)]
        radii = [first["radius_1"], *(i["radius_1"] for i in infos)]
        assert np.all(np.diff(depths) > 0) and np.all(np.diff(radii) > 0), name
        growth[name] = depths[-1] / depths[0]
        env.close()
    assert growth["fast"] > growth["slow"] > 1.0
