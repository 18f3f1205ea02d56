"""Creep in the simulation is the model's (paper Figs. 12-14), and fast-forward does not change it.

Each test builds the Preload scene on a fixed task, plays it with full 1 kHz stepping and
compares what the object does in the gripper with closed forms of the model.
"""

from __future__ import annotations

import numpy as np
import pytest

from visco_gym.model.backend import NUMPY
from visco_gym.sim.preload_scene import CLOSING_TIME, SETTLE_TIME, PreloadScene
from visco_gym.sim.simulator import GRAVITY
from visco_gym.tasks.preload import PreloadTask

OBJECT = {"mass": 0.3, "friction": 0.8, "curvature": 0.0, "half_width": 0.03, "crush_force": 15.0}
FORCE = 10.0  # N per finger


def _scene(hold_time=4.0, fast_forward=False, **overrides):
    task = PreloadTask(
        gamma=1.0,
        hold_time=hold_time,
        object=OBJECT,
        perturbation={"max_force": 0.0},
        timing={"fast_forward": fast_forward},
        **overrides,
    )
    return task, PreloadScene(task), task.sample([0.5] * task.random_slots)


def _creep_after_lift(preload, **overrides):
    """Time since the lift (s), in-hand sag since the lift began (m), and the task's K_t(t)."""
    task, scene, params = _scene(**overrides)
    try:
        trajectory = scene.run(params, preload, 0.0, FORCE, record=True)["trajectory"]
    finally:
        scene.close()
    lifted_at = CLOSING_TIME + SETTLE_TIME + preload
    t, sag = trajectory["time"], trajectory["sag"]
    start = np.searchsorted(t, lifted_at)
    since = t[start:] - lifted_at
    _, k_t, _, _ = task.pad_stiffness(params, FORCE, t[start:], since, NUMPY)
    return since, sag[start:] - sag[start - 1], k_t, params


def _at(times, since, values):
    return np.interp(times, since, values)


def test_in_hand_creep_matches_load_over_summed_tangential_stiffness():
    """Fig. 12: the sag grows at a falling rate and equals m g / (2 K_t(t)) within 10 %."""
    since, sag, k_t, params = _creep_after_lift(preload=1.0)
    after_transient = since >= 0.5
    predicted = params["mass"] * GRAVITY / (2.0 * k_t)
    error = np.abs(sag[after_transient] / predicted[after_transient] - 1.0)
    assert error.max() <= 0.10, error.max()
    samples = _at(np.arange(0.5, 4.01, 0.5), since, sag)
    growth = np.diff(samples)
    assert np.all(growth > 0)  # it grows ...
    assert np.all(np.diff(growth) < 0)  # ... at a falling rate


def test_longer_preload_gives_smaller_displacement_after_lift():
    """Fig. 13: preloading longer stiffens the contact, so the object sinks less."""
    times = np.array([0.5, 1.0, 2.0, 4.0])
    sags = [_at(times, *_creep_after_lift(preload)[:2]) for preload in (0.0, 2.0, 6.0)]
    assert np.all(sags[0] > sags[1]) and np.all(sags[1] > sags[2])
    assert sags[0][0] > 1.1 * sags[2][0]  # a clear difference, not noise


def test_elastic_pads_show_no_creep_after_the_transient():
    since, sag, k_t, params = _creep_after_lift(
        preload=1.0, material={"elastic": 359344.0, "nu": 0.48}
    )
    settled = sag[since >= 0.5]
    assert np.ptp(settled) < 0.01 * settled.mean()
    assert settled.mean() == pytest.approx(params["mass"] * GRAVITY / (2.0 * k_t[-1]), rel=0.05)


def test_fast_forward_leaves_the_creep_where_stepping_takes_it():
    """The jump over a long hold lands on the stepped trajectory's sag."""
    results = []
    for fast_forward in (False, True):
        _task, scene, params = _scene(hold_time=6.0, fast_forward=fast_forward)
        results.append(scene.run(params, 4.0, 0.0, FORCE))
        steps = scene.steps
        scene.close()
    stepped, jumped = results
    assert jumped["sag"] == pytest.approx(stepped["sag"], rel=0.02)
    assert steps < 0.1 * stepped["physics_steps"]


def test_pull_test_drops_the_object_at_the_friction_limit():
    """§IV-C: a downward force ramped until the object slips peaks at 2 mu F_n - m g."""
    peaks = []
    for force in (6.0, 10.0):
        _task, scene, params = _scene(hold_time=1.0)
        peaks.append(scene.pull_test(params, 2.0, 0.0, force)["peak_force"])
        scene.close()
        limit = 2 * OBJECT["friction"] * force - OBJECT["mass"] * GRAVITY
        assert peaks[-1] == pytest.approx(limit, rel=0.10)
    assert peaks[1] > peaks[0]


def test_pull_test_rejects_bad_rates():
    _task, scene, params = _scene(hold_time=1.0)
    with pytest.raises(ValueError, match=r"rate must be a finite force rate > 0 N/s, got -1\.0"):
        scene.pull_test(params, 1.0, 0.0, FORCE, rate=-1.0)
    with pytest.raises(ValueError, match="limit must be a finite force > 0 N, got nan"):
        scene.pull_test(params, 1.0, 0.0, FORCE, limit=float("nan"))
    scene.close()
