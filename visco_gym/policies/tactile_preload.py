"""Tactile Preload policies: the references and the heuristics.

References (:mod:`visco_gym.optimum.tactile_preload`):

- ``clairvoyant``: the best plan knowing the pads' material (reads the hidden quantities of
  ``info["task"]``: an upper bound, not a policy a robot could run);
- ``blind``: the best plan for the material prior, open loop;
- ``estimate-then-act``: the adaptive pose and force, then at each decision the clairvoyant's
  continuation for the maximum-likelihood material of the readings so far.

Heuristics, each closing at offset 0 with the largest force that does not crush and carrying in
a nominal 1 s (``NOMINAL_TRANSPORT``, clipped to the action range):

- ``no-preload``: lift at the first decision and compensate the sag the nominal pads
  (stiffness and time scale 1) would have at the placement: a model without touch;
- ``longest-preload``: the same after the longest preload allowed;
- ``sag-compensated``: lift at the first decision, read the sag and compensate it as read:
  touch without a model of the creep to come;
- ``creep-settled``: wait until the contact radius grows by less than 0.5 % over an interval
  (the creep has settled), lift and compensate the sag as read.
"""

from __future__ import annotations

import numpy as np

from ..optimum import tactile_preload as optimum
from ..tasks import tactile
from ..tasks.tactile_preload import TactilePreloadTask
from . import PlannedPolicy, Policy

NOMINAL_TRANSPORT = 1.0  # s: a 0.2-0.6 m move at 0.2-0.6 m/s
SETTLED_GROWTH = 0.005  # relative growth of the contact radius per interval


class PlanPolicy(PlannedPolicy):
    """Play a plan open loop: close, wait its preload steps, lift, carry in its time."""

    def act(self, obs) -> np.ndarray:
        """Return the plan's action at this step."""
        task, plan = self.task, self._plan
        step, lifted = task.decode_progress(obs)
        go = lifted or step >= plan.preload_steps + 1
        return task.unit_action(
            1.0 if go else -1.0, plan.transport_time, plan.correction, plan.offset, plan.force
        )


class Clairvoyant(PlanPolicy):
    """The best plan knowing the material (from the hidden quantities of ``info["task"]``)."""

    name = "clairvoyant"

    def plan(self, env, info):
        """Return the clairvoyant plan."""
        return optimum.clairvoyant_plan(self.task, info["task"])


class Blind(PlanPolicy):
    """The best plan for the material prior, without touch (observed quantities only)."""

    name = "blind"

    def plan(self, env, info):
        """Return the blind plan."""
        return optimum.cached_blind_plan(self.task, info["task"])


def _heuristic_grasp(task: TactilePreloadTask, params: dict) -> tuple[float, float, float]:
    """Return the heuristics' offset 0, largest safe force and nominal transport time."""
    f_low, f_high = task.action_bounds["force"]
    o_low, o_high = task.action_bounds["offset"]
    t_low, t_high = task.action_bounds["transport_time"]
    force = min(max(float(params["crush_force"]), f_low), f_high)
    return min(max(0.0, o_low), o_high), force, min(max(NOMINAL_TRANSPORT, t_low), t_high)


class NominalModel(PlanPolicy):
    """Offset 0, the largest safe force, a fixed preload, 1 s transport, the nominal sag.

    ``preload_steps`` None: the longest preload allowed. The correction is the sag of pads
    with the configured material's nominal stiffness and time scale (both 1).
    """

    def __init__(self, name: str, preload_steps: int | None):
        self.name, self.preload_steps = name, preload_steps

    def plan(self, env, info):
        """Return the fixed plan for the episode's object."""
        task = self.task
        offset, force, transport = _heuristic_grasp(task, info["task"])
        steps = task.max_preload_steps if self.preload_steps is None else self.preload_steps
        steps = min(steps, task.max_preload_steps)
        nominal = optimum.with_material(optimum.observed_part(info["task"]), 1.0, 1.0)
        t_p = steps * task.dt
        sag = task.placement(nominal, offset, force, t_p + transport, transport, transport)
        low, high = task.action_bounds["correction"]
        correction = min(max(float(np.ravel(sag["sag"])[0]), low), high)
        return optimum.TactilePreloadPlan(offset, force, steps, transport, correction, float("nan"))


class SagCompensated(Policy):
    """Lift (at once, or once the creep has settled), compensate the sag as read."""

    def __init__(self, name: str = "sag-compensated", settle: bool = False):
        self.name, self.settle = name, settle

    def reset(self, env, obs, info) -> None:
        """Take the episode's grasp."""
        super().reset(env, obs, info)
        self.offset, self.force, self.transport = _heuristic_grasp(self.task, info["task"])

    def act(self, obs) -> np.ndarray:
        """Wait (while the contact still grows, if settling), lift, carry with the read sag."""
        task = self.task
        step, lifted = task.decode_progress(obs)
        readings = task.decode_readings(obs)
        correction = None
        if lifted:
            low, high = task.action_bounds["correction"]
            read = 0.5 * (readings[0]["shear_1"] + readings[0]["shear_2"])
            correction = min(max(read, low), high)
            go = True
        elif self.settle and step >= 1:
            growth = np.inf
            if len(readings) >= 2:
                new, old = readings[0], readings[1]
                growth = (new["radius_1"] + new["radius_2"]) / (
                    old["radius_1"] + old["radius_2"]
                ) - 1.0
            go = growth < SETTLED_GROWTH
        else:
            go = step >= 1
        return task.unit_action(
            1.0 if go else -1.0, self.transport, correction, self.offset, self.force
        )


class EstimateThenAct(Policy):
    """Fit the material to the readings by maximum likelihood; act as the clairvoyant would.

    Only the observed quantities and the observations are used. At the close: the adaptive
    pose and force (:func:`~visco_gym.optimum.tactile_preload.adaptive_pose`); at each later
    decision the fit of every reading so far (:func:`~visco_gym.optimum.tactile_preload.
    fit_material`) and the clairvoyant's best continuation for it. While the readings do not
    identify the time scale (all at t = 0) the continuation averages its prior.
    """

    name = "estimate-then-act"

    def reset(self, env, obs, info) -> None:
        """Take the episode's observed quantities and the adaptive pose."""
        super().reset(env, obs, info)
        self.observed = optimum.observed_part(info["task"])
        self.offset, self.force, _ = optimum.cached_adaptive_pose(self.task, self.observed)
        self.readings: list[dict] = []
        self.estimates: list[tuple[float, float]] = []
        self.lift_time: float | None = None

    def act(self, obs) -> np.ndarray:
        """Return the close, a wait, the lift, or the carry with the estimate's plan."""
        task = self.task
        step, lifted = task.decode_progress(obs)
        if step == 0:
            return task.unit_action(-1.0, None, None, self.offset, self.force)
        newest = dict(task.decode_readings(obs)[0])  # one new reading per decision
        if lifted and self.lift_time is None:
            self.lift_time = newest["time"]
        newest["lifted_for"] = newest["time"] - self.lift_time if lifted else -1.0
        self.readings.append(newest)
        s_hat, g_hat = optimum.fit_material(task, self.observed, self.force, self.readings)
        self.estimates.append((s_hat, g_hat))
        estimate = optimum.with_material(self.observed, s_hat, g_hat)
        weights = None
        if not optimum.time_identified(self.readings):
            # Readings at the close fix the stiffness, not the time scale: average its prior.
            times, weights = tactile.log_uniform_nodes(task.config["hidden"]["time_scale"], 9)
            estimate = optimum.with_material(self.observed, np.full(len(times), s_hat), times)
        waited = round(newest["time"] / task.dt) if not lifted else round(self.lift_time / task.dt)
        plan = optimum.best_continuation(
            task,
            estimate,
            self.offset,
            self.force,
            waited,
            weights,
            last_step=waited if lifted else None,
        )
        go = lifted or plan.lift_step <= waited
        return task.unit_action(
            1.0 if go else -1.0, plan.transport_time, plan.correction, self.offset, self.force
        )


def baselines(task: TactilePreloadTask, seed: int = 0) -> list[Policy]:
    """Return the Tactile Preload heuristics."""
    return [
        NominalModel("no-preload", 0),
        NominalModel("longest-preload", None),
        SagCompensated(),
        SagCompensated("creep-settled", settle=True),
    ]


def references(task: TactilePreloadTask) -> dict[str, Policy]:
    """Return the reference policies: clairvoyant, blind and estimate-then-act."""
    return {"clairvoyant": Clairvoyant(), "blind": Blind(), "estimate_then_act": EstimateThenAct()}


def clairvoyant(task: TactilePreloadTask, params: dict):
    """Return the clairvoyant plan of an episode as a callable from observations to actions."""
    policy = Clairvoyant()
    policy.task, policy.params = task, params
    policy._plan = optimum.clairvoyant_plan(task, params)
    return policy.act
