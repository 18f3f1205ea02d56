"""The PyBullet environments against their analytic twins and against full stepping (issue 4).

Each simulated environment plays 200 seeded tasks with random actions (the same actions in
every environment) three ways: with fast-forward (the default), with full 1 kHz stepping, and
as its analytic twin. Two episodes agree when both drop the object, or both reach the
perturbation test with G1-G3 within 10 % and the same survival. Required: the simulated
environment agrees with its twin on >= 90 % of the tasks; fast-forward and full stepping reach
the same survival on >= 95 % and an in-hand sag within 5 % on >= 95 %.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # noqa: F401  (registers the ids)
from visco_gym.envs.agreement import (
    TWINS,
    placement_edge,
    play_episode,
    play_policy,
    reached_test,
    same_outcome,
)
from visco_gym.policies import OptimalPolicy

TASKS = 200
FIRM_SEEDS = range(10)
# Fast-forwarded physics steps / fully stepped, median: Preload jumps over the whole preload and
# hold (measured 0.11); Regrasp steps every move and lift transient (measured 0.43).
# Tactile Preload steps its close, lift transient and placement, and jumps the waits (0.245).
# Tactile Regrasp steps its close, moves, lift and insertion, and jumps the holds (0.296).
STEP_RATIO = {
    "Preload-v0": 0.25,
    "Regrasp-v0": 0.6,
    "TactilePreload-v0": 0.35,
    "TactileRegrasp-v0": 0.4,
}
# Share of random-action episodes that reach the test in both (measured 0.885, 0.875, 0.92,
# and 1.0: a Tactile Regrasp grasp holds the sphere through random decisions)
MIN_TESTED = {
    "Preload-v0": 0.8,
    "Regrasp-v0": 0.8,
    "TactilePreload-v0": 0.8,
    "TactileRegrasp-v0": 0.8,
}
# A placement whose realized load lies this close (a share of the window) to an edge of the
# loads the twin admits may go either way in the simulation; elsewhere survival must agree.
EDGE = 0.1
# Drop rates, simulation against twin, may differ by this much: measured 11.5 / 8.5 % (Preload),
# 6.5 / 12.5 % (Regrasp: the simulated eased grasp holds through some moves that the
# quasi-static twin drops); survival rates must agree within 5 % (46 / 49.5 %, 5 / 5 %).
DROP_RATE_GAP, SURVIVAL_RATE_GAP = 0.08, 0.05


class _Agreement:
    """The agreement tests of one family (a class each: ``--dist loadscope`` runs the families'
    episodes on different workers; one module-scoped fixture kept all four on one)."""

    family: str

    @pytest.fixture(scope="class")
    @classmethod
    def outcomes(cls):
        family = cls.family
        envs = {
            "stepped": gym.make(f"visco_gym/{family}", timing={"fast_forward": False}),
            "fast": gym.make(f"visco_gym/{family}"),
            "twin": gym.make(f"visco_gym/{TWINS[family]}"),
        }
        rows = [
            {name: play_episode(env, seed) for name, env in envs.items()} for seed in range(TASKS)
        ]
        for env in envs.values():
            env.close()
        return family, rows

    @pytest.mark.parametrize("mode", ["fast", "stepped"])
    def test_agrees_with_its_analytic_twin(self, outcomes, mode):
        family, rows = outcomes
        agree = np.mean([same_outcome(row[mode], row["twin"]) for row in rows])
        assert agree >= 0.90, f"{family}: {agree:.3f}"
        # where both reach the test (a drop in both would count as agreement above)
        tested = [r for r in rows if reached_test(r[mode]) and reached_test(r["twin"])]
        assert len(tested) >= MIN_TESTED[family] * TASKS, f"{family}: {len(tested)} tested"
        agree_tested = np.mean([same_outcome(r[mode], r["twin"]) for r in tested])
        assert agree_tested >= 0.90, f"{family}: {agree_tested:.3f} of the tested"
        # the survival and drop rates themselves
        for key, gap in (("survived", SURVIVAL_RATE_GAP), ("dropped", DROP_RATE_GAP)):
            sim_rate = np.mean([bool(r[mode][key]) for r in rows])
            twin_rate = np.mean([bool(r["twin"][key]) for r in rows])
            assert abs(sim_rate - twin_rate) <= gap, f"{family} {key}: {sim_rate} vs {twin_rate}"

    def test_firm_grasps_agree_on_every_seed(self):
        """The optimum's actions hold the object firmly: on every seed the simulation and the
        twin reach the test with G1-G3 within 10 % and the same survival (the check before
        commit 5316fa4 weakened it; measured: G within 6.0 % (Preload), 3.8 % (Regrasp) and
        0.2 % (Tactile Preload), 10 of 10). A placement test (Tactile Preload) is a window of
        admitted loads: where the twin's realized load lies within ``EDGE`` of its edges (seed
        0: 1.3 %) the survival is not compared, and at least 8 of the 10 seeds lie inside."""
        family = self.family
        sim, twin = gym.make(f"visco_gym/{family}"), gym.make(f"visco_gym/{TWINS[family]}")
        same_survival = compared = 0
        for seed in FIRM_SEEDS:
            a = play_policy(sim, OptimalPolicy(), seed)
            b = play_policy(twin, OptimalPolicy(), seed)
            assert reached_test(a) and reached_test(b), f"{family} seed {seed}"
            for key in ("G1", "G2", "G3"):
                assert a[key] == pytest.approx(b[key], rel=0.10), f"{family} seed {seed} {key}"
            if "placement_low" in b and placement_edge(b) < EDGE:
                continue
            compared += 1
            same_survival += bool(a["survived"]) == bool(b["survived"])
        assert compared >= 8 and same_survival == compared, f"{family}: {same_survival}/{compared}"
        sim.close()

    def test_fast_forward_agrees_with_full_stepping(self, outcomes):
        family, rows = outcomes
        same_survival = np.mean([r["fast"]["survived"] == r["stepped"]["survived"] for r in rows])
        assert same_survival >= 0.95, f"{family}: {same_survival:.3f}"
        both_tested = [r for r in rows if reached_test(r["fast"]) and reached_test(r["stepped"])]
        assert len(both_tested) >= 0.8 * TASKS
        sag = np.mean(
            [
                abs(r["fast"]["sag"] - r["stepped"]["sag"]) <= 0.05 * r["stepped"]["sag"]
                for r in both_tested
            ]
        )
        assert sag >= 0.95, f"{family}: {sag:.3f}"
        steps = np.median(
            [r["fast"]["physics_steps"] / r["stepped"]["physics_steps"] for r in rows]
        )
        # and it is what makes the episodes fast (the bounds before commit b0998be loosened both)
        assert steps < STEP_RATIO[family], f"{family}: {steps:.2f}"


# Seconds a family's class takes under ``-n 2`` (measured; the order the units start in,
# tests/conftest.py)
SECONDS = {"Preload-v0": 170, "Regrasp-v0": 160, "TactilePreload-v0": 60, "TactileRegrasp-v0": 230}

# one class per family (pytest collects the classes whose names start with "Test")
for _family in TWINS:
    _name = "Test" + _family.replace("-", "_").replace(".", "_")
    _mark = pytest.mark.heavy(SECONDS.get(_family, 60))
    globals()[_name] = type(_name, (_Agreement,), {"family": _family, "pytestmark": [_mark]})
