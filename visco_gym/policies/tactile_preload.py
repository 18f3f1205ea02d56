"""Tactile Preload policies: the references and the heuristics.

References (:mod:`visco_gym.optimum.tactile_preload`):

- ``clairvoyant``: the best plan knowing the pads' material (reads the hidden quantities of
  ``info["task"]``: an upper bound, not a policy a robot could run);
- ``blind``: the best plan for the material prior, open loop;
- ``estimate-then-act``: the adaptive pose and force, then at each decision the clairvoyant's
  continuation for the maximum-likelihood material of the readings so far.

Heuristics, each with the offset 0 and the largest force that does not crush, carrying in a
nominal 1 s (``NOMINAL_TRANSPORT``; clipped to the action range):

- ``no-preload``: lift at the first decision;
- ``longest-preload``: wait the longest preload allowed;
- ``creep-settled``: a model-free use of touch: lift once the contact radius grows by less than
  ``0.5 %`` over an interval (the creep has settled).
"""

from __future__ import annotations

import numpy as np

from ..optimum import tactile_preload as references
from ..tasks.tactile_preload import TactilePreloadTask
from . import Policy

NOMINAL_TRANSPORT = 1.0  # s: a 0.2-0.6 m move at 0.2-0.6 m/s
SETTLED_GROWTH = 0.005  # relative growth of the contact radius per interval


def _step_of(task: TactilePreloadTask, obs) -> int:
    """Return the number of decisions taken, from an observation."""
    return round((float(obs[0]) + 1.0) / 2.0 * task.horizon)


class PlanPolicy(Policy):
    """Play a plan open loop: close, wait its preload steps, lift and carry in its time."""

    def plan(self, env, info) -> references.TactilePreloadPlan:
        """Return the episode's plan."""
        raise NotImplementedError

    def reset(self, env, obs, info) -> None:
        """Make the episode's plan."""
        super().reset(env, obs, info)
        self._plan = self.plan(env, info)

    def act(self, obs) -> np.ndarray:
        """Return the plan's action at this step."""
        task, plan = self.task, self._plan
        step = _step_of(task, obs)
        command = 1.0 if step >= plan.preload_steps + 1 else -1.0
        return task.unit_action(command, plan.transport_time, plan.offset, plan.force)


class Clairvoyant(PlanPolicy):
    """The best plan knowing the material (from the hidden quantities of ``info["task"]``)."""

    name = "clairvoyant"

    def plan(self, env, info):
        """Return the clairvoyant plan."""
        return references.clairvoyant_plan(self.task, info["task"])


class Blind(PlanPolicy):
    """The best plan for the material prior, without touch (observed quantities only)."""

    name = "blind"

    def plan(self, env, info):
        """Return the blind plan."""
        return references.cached_prior_analysis(self.task, info["task"]).blind


class FixedPlan(PlanPolicy):
    """Offset 0, the largest safe force, a fixed preload (None: the longest) and 1 s transport."""

    def __init__(self, name: str, preload_steps: int | None):
        self.name, self.preload_steps = name, preload_steps

    def plan(self, env, info):
        """Return the fixed plan for the episode's object."""
        task = self.task
        f_low, f_high = task.action_bounds["force"]
        force = min(max(float(info["task"]["crush_force"]), f_low), f_high)
        o_low, o_high = task.action_bounds["offset"]
        t_low, t_high = task.action_bounds["transport_time"]
        steps = task.max_preload_steps if self.preload_steps is None else self.preload_steps
        return references.TactilePreloadPlan(
            min(max(0.0, o_low), o_high),
            force,
            min(steps, task.max_preload_steps),
            min(max(NOMINAL_TRANSPORT, t_low), t_high),
            float("nan"),
        )


class CreepSettled(FixedPlan):
    """Lift once the contact radius grows by less than 0.5 % over an interval."""

    def __init__(self):
        super().__init__("creep-settled", None)

    def act(self, obs) -> np.ndarray:
        """Wait while the contact still grows, then lift and carry in the nominal time."""
        task, plan = self.task, self._plan
        step = _step_of(task, obs)
        readings = task.decode_readings(obs)
        settled = False
        if step >= 2 and len(readings) >= 2:
            new, old = readings[0], readings[1]
            growth = (new["radius_1"] + new["radius_2"]) / (old["radius_1"] + old["radius_2"]) - 1.0
            settled = growth < SETTLED_GROWTH
        forced = step >= plan.preload_steps + 1
        command = 1.0 if step >= 1 and (settled or forced) else -1.0
        return task.unit_action(command, plan.transport_time, plan.offset, plan.force)


class EstimateThenAct(Policy):
    """Fit the material to the readings by maximum likelihood; act as the clairvoyant would.

    Only the observed quantities and the observations are used. At the close: the adaptive
    pose and force (:class:`~visco_gym.optimum.tactile_preload.PriorAnalysis`); at each later
    decision the fit of every reading so far (:func:`~visco_gym.optimum.tactile_preload.
    fit_material`) and the clairvoyant's best continuation for it.
    """

    name = "estimate-then-act"

    def reset(self, env, obs, info) -> None:
        """Take the episode's observed quantities and the adaptive pose."""
        super().reset(env, obs, info)
        self.observed = references.observed_part(info["task"])
        prior = references.cached_prior_analysis(self.task, self.observed)
        self.offset, self.force = prior.offset, prior.force
        self.readings: list[dict] = []
        self.estimates: list[tuple[float, float]] = []

    def act(self, obs) -> np.ndarray:
        """Return the close, a wait or the lift with the estimate's transport time."""
        task = self.task
        step = _step_of(task, obs)
        if step == 0:
            return task.unit_action(-1.0, None, self.offset, self.force)
        newest = task.decode_readings(obs)[0]  # one new reading per decision
        self.readings.append(newest)
        s_hat, g_hat = references.fit_material(task, self.observed, self.force, self.readings)
        self.estimates.append((s_hat, g_hat))
        estimate = {**self.observed, "stiffness_scale": s_hat, "time_scale": g_hat}
        weights = None
        if not references.time_identified(self.readings):
            # Readings at the close fix the stiffness, not the time scale: average its prior.
            times, weights = references.tactile.log_uniform_nodes(
                task.config["hidden"]["time_scale"], 9
            )
            estimate.update(stiffness_scale=np.full(len(times), s_hat), time_scale=times)
        steps, transport, _ = references.best_continuation(
            task, estimate, self.offset, self.force, step - 1, weights
        )
        command = 1.0 if steps <= step - 1 else -1.0
        return task.unit_action(command, transport, self.offset, self.force)


def baselines(task: TactilePreloadTask, seed: int = 0) -> list[Policy]:
    """Return the Tactile Preload heuristics and the blind and estimate-then-act references."""
    return [
        FixedPlan("no-preload", 0),
        FixedPlan("longest-preload", None),
        CreepSettled(),
        Blind(),
        EstimateThenAct(),
    ]


def clairvoyant(task: TactilePreloadTask, params: dict):
    """Return the clairvoyant plan of an episode as a callable from observations to actions."""
    policy = Clairvoyant()
    policy.task, policy.params = task, params
    policy._plan = references.clairvoyant_plan(task, params)
    return policy.act
