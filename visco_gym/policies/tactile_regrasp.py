"""Tactile Regrasp policies: the references and the heuristics.

References (:mod:`visco_gym.optimum.tactile_regrasp`):

- ``clairvoyant``: the best plan knowing fingertip 1's material (reads the hidden quantities of
  ``info["task"]``: an upper bound, not a policy a robot could run);
- ``blind``: the best plan for the material prior, open loop;
- ``estimate-then-act``: wait one interval, then at each decision the clairvoyant's continuation
  for the maximum-likelihood material of the readings so far.

Heuristics:

- ``never-regrasp``: the best policy that never regrasps, knowing the material (an upper bound
  on every policy kept at the first grasp; the acceptance line compares it with the
  clairvoyant);
- ``nominal-model``: the clairvoyant's plan for the nominal pad (stiffness and time scale 1):
  a model without touch;
- ``drift-as-read``: stay at the first grasp, lift at once, insert at once, correcting the drift
  and sag as read at the lift and the press's deflection of the nominal pad (touch without a
  model of the creep to come).
"""

from __future__ import annotations

import numpy as np

from ..optimum import tactile_regrasp as optimum
from ..tasks.regrasp import KEEP, LIFT, REGRASP
from ..tasks.tactile_regrasp import TactileRegraspTask
from . import PlannedPolicy, Policy


class PlanPolicy(PlannedPolicy):
    """Play a plan open loop: regrasp at once (if it moves), lift, hold, insert."""

    def act(self, obs) -> np.ndarray:
        """Return the plan's action at this step."""
        task, plan = self.task, self._plan
        progress = task.decode_progress(obs)
        step = progress["step"]
        if progress["lifted"]:
            held = step - plan.lift_step - 1
            command = LIFT if held >= plan.hold_steps else KEEP
            return task.unit_action(command, None, plan.correction)
        if step == 0 and plan.index != progress["theta_index"]:
            return task.unit_action(REGRASP, plan.index)
        return task.unit_action(LIFT if step >= plan.lift_step else KEEP)


class Clairvoyant(PlanPolicy):
    """The best plan knowing the material (``regrasp=False``: the best never-regrasp plan)."""

    def __init__(self, name: str = "clairvoyant", regrasp: bool = True):
        self.name, self.regrasp = name, regrasp

    def plan(self, env, info):
        """Return the clairvoyant plan."""
        return optimum.clairvoyant_plan(self.task, info["task"], self.regrasp)


class Blind(PlanPolicy):
    """The best plan for the material prior, without touch (observed quantities only)."""

    name = "blind"

    def plan(self, env, info):
        """Return the blind plan."""
        return optimum.cached_blind_plan(self.task, info["task"])


class NominalModel(PlanPolicy):
    """The clairvoyant's plan for the nominal pad: stiffness and time scale 1."""

    name = "nominal-model"

    def plan(self, env, info):
        """Return the plan for the nominal material."""
        nominal = optimum.with_material(self.task, optimum.observed_part(info["task"]), 1.0, 1.0)
        return optimum.clairvoyant_plan(self.task, nominal)


class DriftAsRead(Policy):
    """Stay, lift at once, insert at once: the drift and sag as read, the press nominal.

    Touch for the displacement so far, the nominal pad's model (stiffness and time scale 1)
    for the press's deflection; nothing predicts the creep over the transport.
    """

    name = "drift-as-read"

    def reset(self, env, obs, info) -> None:
        """Keep the first reading (the drift's zero) and the nominal pad's episode."""
        super().reset(env, obs, info)
        self.first = self.task.decode_readings(obs)[-1]
        observed = optimum.observed_part(info["task"])
        self.nominal = optimum.with_material(self.task, observed, 1.0, 1.0)

    def act(self, obs) -> np.ndarray:
        """Lift at the first decision; insert with the read displacement at the next."""
        task = self.task
        progress = task.decode_progress(obs)
        if not progress["lifted"]:
            return task.unit_action(LIFT)
        newest = task.decode_readings(obs)[0]
        drift = newest["indentation_1"] - self.first["indentation_1"]
        t_t = float(self.nominal["transport"])
        terms = task.insertion_terms(
            self.nominal, progress["theta_index"], newest["time"] + t_t, t_t
        )
        press = 0.5 * (float(terms["f_low"]) + float(terms["f_high"]))
        if not float(terms["f_low"]) <= float(terms["f_high"]):
            press = 1.0 - 0.5 * task.config["insertion"]["spread"]
        correction = (
            drift + press * float(terms["b_x"]),
            -newest["shear_1"] + press * float(terms["b_z"]),
        )
        return task.unit_action(LIFT, None, correction)


class EstimateThenAct(Policy):
    """Fit fingertip 1's material to the readings by maximum likelihood; act as the clairvoyant.

    Only the observed quantities and the observations are used. The first decision waits one
    interval (a reading at t = 0 identifies the stiffness scale, not the time scale); then at
    each decision the fit of every reading so far (:func:`~visco_gym.optimum.tactile_regrasp.
    fit_material`) and the clairvoyant's continuation for it.
    """

    name = "estimate-then-act"

    def reset(self, env, obs, info) -> None:
        """Take the episode's observed quantities and the first reading."""
        super().reset(env, obs, info)
        self.observed = optimum.observed_part(info["task"])
        self.readings: list[dict] = []
        self.estimates: list[tuple[float, float]] = []
        self.lift_step: int | None = None

    def act(self, obs) -> np.ndarray:
        """Return keep, regrasp, lift, hold or insert for the current estimate."""
        task = self.task
        progress = task.decode_progress(obs)
        if progress["lifted"] and self.lift_step is None:
            self.lift_step = progress["step"] - 1
        newest = dict(task.decode_readings(obs)[0])  # one new reading per decision
        newest["index"] = progress["theta_index"]
        moving = progress["move_left"] > 0
        newest["fraction"] = task.config["regrasp"]["hold_fraction"] if moving else 1.0
        lifted_for = (
            (progress["step"] - self.lift_step - 1) * task.dt if progress["lifted"] else -1.0
        )
        newest["lifted_for"] = lifted_for
        self.readings.append(newest)
        if not optimum.time_identified(self.readings):
            return task.unit_action(KEEP)
        s_hat, g_hat = optimum.fit_material(task, self.observed, self.readings)
        self.estimates.append((s_hat, g_hat))
        estimate = optimum.with_material(task, self.observed, s_hat, g_hat)
        command, index, correction = optimum.best_continuation(
            task, estimate, progress, self.lift_step
        )
        return task.unit_action(command, index, correction)


def teacher(task: TactileRegraspTask, params: dict, state: dict) -> tuple[np.ndarray, np.ndarray]:
    """Return the privileged teacher's action in a state, and the weight of imitating each entry.

    The teacher of imitation training (``algorithm: dagger``, agents/imitation.py): estimate-
    then-act told the true material. It waits at the first decision, as estimate-then-act does
    (a policy cannot know the creep's time scale before a reading has shown it, so a teacher
    that lifts at once would teach what no observation supports), then plays the clairvoyant's
    continuation from the state (:func:`~visco_gym.optimum.tactile_regrasp.best_continuation`).

    Weights per entry of ``(command, angle, correction_x, correction_z)``: none during a move
    (the task ignores actions then); the command at every free decision; the angle before the
    lift (its label the teacher's target, the current angle when it does not regrasp); the
    correction once lifted, labelled in every lifted state with the best correction for
    inserting now (:meth:`~visco_gym.tasks.tactile_regrasp.TactileRegraspTask.best_correction`),
    whether the teacher inserts or holds, so a student that inserts earlier than its teacher
    still learns where to aim.
    """
    step = round(float(state["step"]))
    lifted = float(state["lifted"]) > 0
    progress = {
        "step": step,
        "lifted": lifted,
        "theta_index": round(float(state["theta_index"])),
        "move_left": round(float(state["move_left"])),
        "target_index": round(float(state["target_index"])),
    }
    weight = np.zeros(4, dtype=np.float32)
    if progress["move_left"] > 0:
        return task.unit_action(KEEP), weight
    weight[0] = 1.0
    if step == 0:
        command, index, correction = KEEP, None, (0.0, 0.0)
    else:
        held_steps = round(float(state["held"]) / task.dt)
        lift_step = step - 1 - held_steps if lifted else None
        command, index, correction = optimum.best_continuation(task, params, progress, lift_step)
    if lifted:
        weight[2:] = 1.0
        if command != LIFT:  # holding: label the correction for inserting now all the same
            terms = task.plan_terms(
                params, progress["theta_index"], state["preload"], state["held"]
            )
            correction = tuple(float(c) for c in task.best_correction(terms))
    else:
        weight[1] = 1.0
    index = progress["theta_index"] if index is None else index
    return task.unit_action(command, index, correction), weight


def baselines(task: TactileRegraspTask, seed: int = 0) -> list[Policy]:
    """Return the Tactile Regrasp heuristics."""
    return [Clairvoyant("never-regrasp", regrasp=False), NominalModel(), DriftAsRead()]


def references(task: TactileRegraspTask) -> dict[str, Policy]:
    """Return the reference policies: clairvoyant, blind and estimate-then-act."""
    return {"clairvoyant": Clairvoyant(), "blind": Blind(), "estimate_then_act": EstimateThenAct()}


def clairvoyant(task: TactileRegraspTask, params: dict):
    """Return the clairvoyant plan of an episode as a callable from observations to actions."""
    policy = Clairvoyant()
    policy.task, policy.params = task, params
    policy._plan = optimum.clairvoyant_plan(task, params)
    return policy.act
