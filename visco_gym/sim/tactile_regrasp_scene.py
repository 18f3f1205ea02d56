"""The Tactile Regrasp task played out in PyBullet: feel fingertip 1 creep, regrasp, insert.

The world is the Regrasp scene's (three fingertips on a sphere resting on a pedestal,
:mod:`visco_gym.sim.regrasp_scene`), played one decision at a time on the task's timeline
(:mod:`visco_gym.tasks.tactile_regrasp`): a keep is a hold of one control interval
(fast-forwarded quasi-statically by default), a regrasp the Regrasp scene's move over
``regrasp.duration``, then the lift, holds in the air, and the insertion: the transport's time
held, then the press pushed on the object and its displacement in the hand compared with the
fixture's clearance, less the robot's correction.

**The hand's frame is fingertip 1's mount.** The task's fingertip 1 is the fixed thumb and
fingertips 2-3 are force-controlled, so the object drifts toward fingertip 1 as its pad creeps
(its indentation ``F_1 / K_n1(t)`` grows) and as a regrasp changes ``F_1``. The simulated
fingers are all held by stiff position motors with the creep feed-forward
(:mod:`visco_gym.sim.episode`): each pad's contact stays where it is in the world, so the
object's weight and the press meet the stiffness of three held pads, as in the twin's grasp
matrix. The creep then shows as fingertip 1's finger advancing toward the object; seen from
that finger's link (the thumb's mount: the frame the robot's fixture pose is given in) the
object moves by exactly the growth of pad 1's indentation, and fingertips 2-3 follow it, as
force-controlled fingers do. Every displacement in the hand is measured in that frame: the
object's position relative to fingertip 1's finger link, since the grasp closed.

The task's timeline treats the close, the lift and the insertion as instantaneous; the scene
plays them out (the force ramp, a minimum-jerk rise and its transient, the press's ramp) with
the contacts' clocks frozen (:meth:`~visco_gym.sim.episode.GraspEpisode.freeze`), so that the
ages at every reading are the task's. At the lift every pad is reseated (its tangential and
torsion springs unloaded): the close and the moves leave them loaded against the pedestal's
friction, which the twin's contacts, tangentially unloaded until the weight comes, do not know.

The readings of fingertip 1 come from the simulation through the task's sensor (its noise and
quantum), as in :mod:`visco_gym.sim.tactile_preload_scene`: the indentation from the pad's
normal joint, the contact radius from the pad model at the normal force the simulation reports
and the contact's age, the shear from the pad's tangential deflection along the vertical (its
springs unloaded at the lift, so that it is the weight's; a reference taken after the reseat
would count the pedestal's friction, which loads them again until the sphere leaves it), the
force from its contact points.

The insertion: the realized press ``press_fraction P`` along ``insertion.axis``, ramped over
``LOAD_RAMP`` s and held ``LOAD_HOLD`` s on the object's centre; it succeeds when all three
fingertips still hold the object and its displacement in the hand since the close, less the
correction, stays within ``placement.translation`` per axis and its rotation since the lift
within ``placement.rotation``. ``expected_success`` (a training signal, the success's
expectation over the realized press) is the twin's closed form for the episode's material.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.backend import SCALAR
from ..tasks.tactile_regrasp import TactileRegraspTask
from .episode import GraspEpisode
from .regrasp_scene import CLOSING_TIME, SETTLE_TIME, TRANSIENT_TIME, RegraspScene
from .tactile_preload_scene import LOAD_HOLD, LOAD_RAMP, simulated_pad

# what the insertion reports (zero before it), as the twin's info has it
INSERTION_KEYS = (
    "inserted",
    "dropped",
    "sag",
    "press_fraction",
    "insertion_low",
    "insertion_high",
    "expected_success",
)
LIFT_HEIGHT = 0.005  # m: clears the pedestal
LIFT_SPEED = 0.025  # m/s: a minimum-jerk rise in 0.2 s, peaking at 0.72 m/s^2 (7 % of g)
LIFT_TRANSIENT = 0.1  # s stepped after the rise, clocks frozen, before its reading


class TactileRegraspScene(RegraspScene):
    """Runs Tactile Regrasp episodes in its own world, one decision at a time (:class:`Scene`)."""

    # The object rests on the pedestal while the fingers regrip: one correction leaves the
    # forces up to 10 % off, four 10 ms apart up to 4 % (the fingers all move at once and the
    # pedestal's friction takes the imbalance); the drift in the hand, F_1 / K_n1, must be
    # the task's. Eight 5 ms apart: within 2 %.
    regrip_corrections = 8
    regrip_settle = 0.005
    # PyBullet's early exit on the solver's residual lets fingertip 1's pad creep over the
    # sphere at ~16 um/s: microns of shear, the sensor's signal
    exact_solver = True

    def __init__(self, task: TactileRegraspTask, gui: bool = False, preview: bool = False, **world):
        super().__init__(task, gui, preview, **world)
        self.closed_at: np.ndarray | None = None  # object rel. fingertip 1's mount at the close
        self.closed_depth = 0.0  # pad 1's indentation at the close (m)
        self.lift_orientation: np.ndarray | None = None

    def contact_radii(self, params: dict, forces: np.ndarray) -> list[float]:
        """Return each fingertip's contact radius (m) at its grasp force as the grasp closes."""
        a_1 = self.task.pad(params, float(forces[0]), 0.0, 0.0, SCALAR)[0]
        a_2 = self.task.elastic_pad(params, float(forces[1]), SCALAR)[0]
        return [float(a_1), float(a_2), float(a_2)]

    def close_grasp(self, episode: GraspEpisode) -> None:
        """Close with the clocks frozen (the task's close is instantaneous): the ages start at 0."""
        episode.freeze()
        episode.close(CLOSING_TIME, SETTLE_TIME)
        episode.thaw()
        # the twin's planar contacts resist the sphere's turn with K_m (a solid sphere's inertia)
        episode.resist_turns(0.4 * episode.mass * self.params["radius"] ** 2)
        self.closed_at = self.in_thumb_frame()
        self.closed_depth = abs(float(episode.control.pad_state()[0][0, 0]))

    # --- the scene API --------------------------------------------------------------------------
    def reset(self, params: dict) -> None:
        """Start a fresh world with the sphere grasped at the episode's first angle."""
        self.params = params
        self.start(params, float(self.task.thetas[int(params["initial_index"])]))
        self.lift_orientation = None

    def play(self, decision: dict) -> dict:
        """Play one decision interval; return the grasp, the reading and the insertion's test."""
        if self.params is None:
            raise RuntimeError("call reset() before play()")
        params, ep, task = self.params, self.episode, self.task
        if decision["regrasp"]:
            self.begin_move(decision["state"]["target_index"])
        if self.move is not None:
            self._move(params, ep.sim.time + task.dt)
        elif decision["lift"]:
            self._lift()
        elif decision["insert"]:
            ep.hold(float(params["transport"]), transient=0.0 if self.settled else TRANSIENT_TIME)
            self.settled = True
            ep.freeze()  # the press is instantaneous in the task's timeline
        else:  # a keep before the lift or a hold after it
            ep.hold(task.dt, transient=0.0 if self.settled else TRANSIENT_TIME)
            self.settled = True
        out = ep.measure()
        reading, pad = self.read(params, out, float(decision["state"]["step"]))
        out.update(pad)
        out["reading"], out["time"] = reading, out["t_n"]
        out["t_m"] = out["t_t"]
        held = ep.kept() and ep.held
        out.update(dict.fromkeys(INSERTION_KEYS, 0.0))
        if decision["insert"]:
            out.update(self._insert(params, decision, held))
        out["physics_steps"] = ep.steps
        return out

    def initial_reading(self) -> list:
        """Return fingertip 1's reading of the closed grasp (t = 0, the noise stream's tick 0)."""
        return self.read(self.params, self.episode.measure(), 0.0)[0]

    # --- the phases -----------------------------------------------------------------------------
    def _lift(self) -> None:
        """Reseat the pads, lift (the weight loads them) and step the transient, clocks frozen."""
        ep = self.episode
        ep.freeze()
        ep.reseat(range(len(ep.forces)))
        ep.advance(SETTLE_TIME)  # the reseated pads take up their contacts again
        self.lift_orientation = ep.orientation()
        ep.lift(LIFT_HEIGHT, LIFT_SPEED, smooth=True)
        ep.advance(LIFT_TRANSIENT)
        ep.thaw()
        self.settled = True

    def _insert(self, params: dict, decision: dict, held: bool) -> dict:
        """Push the press on the object: the fixture's test (clocks frozen)."""
        ep, task = self.episode, self.task
        window = self._twin_window(params, decision)
        sag = ep.sag(since_lift=True)
        press = float(params["press_fraction"] * params["press"])
        psi = float(params["axis"])
        push = [press * math.cos(psi), 0.0, press * math.sin(psi)]
        # the turn since the lift; the displacement relative to fingertip 1's mount, below
        _, rotation, _ = ep.push_test(
            push, LOAD_HOLD, (ep.in_hand(), self.lift_orientation), ramp=LOAD_RAMP
        )
        moved = self.in_thumb_frame() - self.closed_at
        still_held = ep.kept() and len(ep.contacts()) == 3
        clearance = task.config["placement"]
        c_x, c_z = float(decision["correction_x"]), float(decision["correction_z"])
        inside = (
            abs(moved[0] - c_x) <= clearance["translation"]
            and abs(moved[2] - c_z) <= clearance["translation"]
            and rotation <= clearance["rotation"]
        )
        return {
            **window,
            "inserted": float(held and still_held and inside),
            "dropped": float(not held),
            "sag": sag,
            "press_fraction": float(params["press_fraction"]),
            "press": press,
            "insertion_displacement": [float(moved[0]), float(moved[2])],
            "insertion_rotation": rotation,
        }

    def _twin_window(self, params: dict, decision: dict) -> dict:
        """Return the twin's closed form of the insertion.

        The press fractions it admits and the success's expectation over the realized press
        (``expected_success``, a training signal).
        """
        task, state = self.task, decision["state"]
        t_t = state["held"] + params["transport"]
        terms = task.insertion_terms(
            params, state["theta_index"], state["preload"] + t_t, t_t, xp=SCALAR
        )
        c_x, c_z = decision["correction_x"], decision["correction_z"]
        low, high = task.admitted_fractions(terms, c_x, c_z)
        probability = task.success_probability(terms, c_x, c_z)
        return {
            "insertion_low": float(low),
            "insertion_high": float(high),
            "expected_success": float(task.config["reward"]["success"] * probability),
        }

    # --- the readings ---------------------------------------------------------------------------
    def in_thumb_frame(self) -> np.ndarray:
        """Return the object's position relative to fingertip 1's finger link (m, world axes)."""
        ep = self.episode
        mount = ep.sim.link_positions(ep.gripper.body, [ep.gripper.fingers[0]])[0]
        return ep.sim.body_position(ep.obj) - mount

    def read(self, params: dict, measured: dict, tick: float) -> tuple[list, dict]:
        """Return the sensor's reading of fingertip 1 (``READING_FIELDS``), and its contact.

        ``measured`` is :meth:`~visco_gym.sim.episode.GraspEpisode.measure`'s; ``tick`` the
        reading's index in the episode's noise stream.
        """
        ep = self.episode
        q, _ = ep.control.pad_state()
        force = float(measured["contact_forces"][0])
        a, k_n, k_t = simulated_pad(self.task, params, force, measured["t_n"], measured["t_t"])
        depth = abs(float(q[0, 0]))
        # the springs were reseated at the lift: their deflection since is the weight's
        shear = 0.0 if ep.lifted_at is None else -ep.vertical_deflection(q, 0)
        reading = self.task.sensor.read([depth, a, shear, force], params, tick, SCALAR)
        contact = {"K_n": k_n, "K_t": k_t, "contact_radius": a, "drift": depth - self.closed_depth}
        return reading, contact
