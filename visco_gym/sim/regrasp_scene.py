"""The Regrasp task played out in PyBullet: three fingertips on a sphere, moves between decisions.

The gripper holds the sphere in the vertical x-z plane. Fingertip 1 presses from ``+x``
(contact ``(r, 0)``, viscoelastic pad); fingertips 2-3 (elastic pads) sit on arms that turn
about the sphere's centre, at ``(-r cos theta, -+r sin theta)``. Grasp forces are the task's:
``F`` on fingertips 2-3 and ``F_1 = 2 F cos(theta)`` on fingertip 1 (equilibrium). Before the
lift the sphere rests on a pedestal; the lift raises the palm off it and the weight loads the
contacts tangentially.

A regrasp turns both arms from the old theta to the new one over ``regrasp.duration``: the two
fingertips slide over the sphere, force controlled at ``regrasp.hold_fraction`` of their force,
while fingertip 1 holds its position. After the lift a move that cannot carry the weight drops
the sphere physically. Keeping is a hold at constant loads (fast-forwarded by default, see
:mod:`visco_gym.sim.episode`); the perturbation test pushes the sphere for
``perturbation.duration`` at the decision the task draws.

Each decision the scene plays is given by the task's transition (old and new state), so the
sequence of moves, lifts and tests is the analytic twin's; what happens to the sphere is the
simulation's.
"""

from __future__ import annotations

import math

import numpy as np

from ..assets import APPROACH_GAP, three_finger_gripper
from ..model.backend import NUMPY
from ..model.contact import contact_radius_from_g
from ..tasks.common import TORSION_FRICTION_FACTOR
from ..tasks.regrasp import RegraspTask
from .episode import GraspEpisode
from .scene import Scene

PEDESTAL_HALF = 0.006  # m, half side of the square post under the sphere
CLOSING_TIME = 0.05  # s to ramp the grasp forces
SETTLE_TIME = 0.05  # s after closing
LIFT_HEIGHT = 0.02  # m
LIFT_SPEED = 0.2  # m/s (the lift fits in one decision interval)
TRANSIENT_TIME = 0.1  # s stepped after a lift or a move before a fast-forward jump
REGRIP_TIME = 0.05  # s at the end of a move with fingertips 2-3 at the new angle
PLACE_SETTLE_TIME = 0.01  # s after placing them, before their forces are set


class RegraspScene(Scene):
    """Runs Regrasp episodes in its own world, one decision at a time (:class:`Scene`)."""

    # The grasp plane nearly face on: the sphere, the three pads, their fingers and arms; the
    # close-up, the sphere and its contacts
    CAMERA = {**Scene.CAMERA, "target": "object"}
    CLOSE_UP = {**CAMERA, "distance": 0.14}

    # Force corrections after a regrip, regrip_settle s apart (all within REGRIP_TIME): each
    # moves the fingers to where their pads' springs give their forces.
    regrip_corrections = 1
    regrip_settle = PLACE_SETTLE_TIME

    def __init__(self, task: RegraspTask, gui: bool = False, preview: bool = False, **world):
        super().__init__(task, gui, preview, **world)
        self.episode: GraspEpisode | None = None
        self.theta = self.theta0 = 0.0  # now, and where the arms were built (rad)
        self.move: dict | None = None  # the regrasp under way
        self.settled = True  # no transient (lift, move) to step through before a jump
        self.slipped = False

    @property
    def steps(self) -> int:
        """Physics steps of the episode so far."""
        return 0 if self.episode is None else self.episode.steps

    def forces(self, params: dict, theta: float) -> np.ndarray:
        """Grasp forces (N) of fingertips 1-3 at ``theta``: ``(2 F cos theta, F, F)``."""
        f = params["force"]
        return np.array([2.0 * f * math.cos(theta), f, f])

    # --- the scene API --------------------------------------------------------------------------
    def reset(self, params: dict) -> None:
        """Start a fresh world with the sphere grasped at the task's first angle (:meth:`start`)."""
        self.params = params
        self.start(params, float(self.task.thetas[self.task.initial_index]))

    def play(self, decision: dict) -> dict:
        """Play one decision interval of the task (:meth:`decide`)."""
        if self.params is None:
            raise RuntimeError("call reset() before play()")
        return self.decide(
            self.params,
            decision["state"],
            bool(decision["regrasp"]),
            bool(decision["lift"]),
            bool(decision["test"]),
        )

    # --- an episode -----------------------------------------------------------------------------
    def start(self, params: dict, theta: float) -> GraspEpisode:
        """Build a fresh world: the sphere on its pedestal, grasped at ``theta`` and settled."""
        sim, task = self.sim, self.task
        sim.reset_world()
        r = params["radius"]
        sim.add_ground(friction=0.5)
        height = 2.0 * r  # of the pedestal's top
        sim.add_post("pedestal", [PEDESTAL_HALF, PEDESTAL_HALF, height / 2], [0, 0, height / 2])
        centre = (0.0, 0.0, height + r)
        obj = sim.add_sphere("object", r, params["mass"], centre, params["friction"])
        gripper = three_finger_gripper(sim, centre, r, theta, task.config["fingertip_radius"])
        self.gripper = gripper
        forces = self.forces(params, theta)
        # Torsional friction of a soft contact, (3 pi / 16) mu a N (see the Preload scene).
        # Bullet multiplies the bodies' spinning frictions: the sphere carries the mean contact
        # radius and each pad its own as a multiple of it.
        a = self.contact_radii(params, forces)
        a_mean = float(np.mean(a))
        sim.set_spinning_friction(obj, -1, TORSION_FRICTION_FACTOR * params["friction"] * a_mean)
        for link, a_i in zip(gripper.pad_links, a, strict=True):
            sim.set_spinning_friction(gripper.body, link, a_i / a_mean)

        episode = GraspEpisode(
            sim,
            gripper,
            obj,
            task.contact_law(params),
            forces,
            params["mass"],
            self.fast_forward,
            record=self.recording,
        )
        self.episode = self.last_episode = episode
        self.close_grasp(episode)
        self.theta, self.theta0 = theta, theta
        self.radius, self.reach = r, r + APPROACH_GAP
        self.move, self.settled = None, True
        self.slipped = False  # a fingertip slipped during a move after the lift
        return episode

    def contact_radii(self, params: dict, forces: np.ndarray) -> list[float]:
        """Return each fingertip's contact radius (m) at its grasp force as the grasp closes."""
        task = self.task
        radius = task.elastic_contacts(params, NUMPY)[0]
        fingertip_1 = task.by_material(params, lambda m: m)  # the episode's material
        return [
            float(contact_radius_from_g(material, task.creep, f, radius, 1.0, NUMPY))
            for material, f in zip(
                (fingertip_1, task.others, task.others), forces.tolist(), strict=True
            )
        ]

    def close_grasp(self, episode: GraspEpisode) -> None:
        """Close the fingertips on the sphere (forces ramped, settled, then held)."""
        episode.close(CLOSING_TIME, SETTLE_TIME)

    def decide(self, params: dict, after: dict, regrasped: bool, lifting: bool, test: bool):
        """Play one decision interval, which leaves the task in state ``after``.

        ``regrasped``: a move to ``after["target_index"]`` begins; ``lifting``: the lift
        begins; ``test``: the perturbation comes at the interval's end. Returns the simulated
        outcome: ``dropped``, G1-G3 of the grasp the simulation holds at the interval's end
        and, after a test, its ``survived``, ``displacement``, ``rotation`` and ``sag``.
        """
        ep, task = self.episode, self.task
        end = ep.sim.time + task.dt
        if regrasped:
            self.begin_move(after["target_index"])
        if self.move is not None:
            self._move(params, end)
        elif lifting:
            ep.lift(LIFT_HEIGHT, LIFT_SPEED)
            ep.hold(end - ep.sim.time, transient=TRANSIENT_TIME)
        else:
            ep.hold(task.dt, transient=0.0 if self.settled else TRANSIENT_TIME)
            self.settled = True
        out = ep.measure()
        out["t_m"] = out["t_t"]
        out["dropped"] = self.slipped or not (ep.kept() and ep.held)
        if test and not out["dropped"]:
            cfg = task.config
            psi = params["direction"]
            push = params["magnitude"] * np.array([math.cos(psi), 0.0, math.sin(psi)])
            out.update(ep.perturb(push, cfg["perturbation"]["duration"], cfg["tolerance"]))
        out["physics_steps"] = ep.steps
        return out

    def begin_move(self, target_index) -> None:
        """Begin a move to grid angle ``target_index``: it takes the next move_steps decisions."""
        sim, task = self.episode.sim, self.task
        self.move = {
            "start": sim.time,
            "from": self.theta,
            "to": float(task.thetas[int(target_index)]),
            "finish": sim.time + task.move_steps * task.dt,
        }

    def _move(self, params: dict, end: float) -> None:
        """Play the move under way until ``end`` (a decision's end).

        The task's move is a loosened grasp at the old angle for the move's duration, then the
        new grasp at full force. Played out: at the move's start all three fingertips ease to
        the hold fraction of their forces and are held there, the hazard of the move (after
        the lift, friction at the eased forces must carry the weight). ``REGRIP_TIME`` before
        the move ends, fingertips 2-3 are placed at the new angle (a kinematic stand-in for
        lifting them off and setting them down again, :meth:`_place`), form fresh contacts
        and, with fingertip 1, press with the full forces again.
        """
        ep, move = self.episode, self.move
        fraction = self.task.config["regrasp"]["hold_fraction"]
        place_at = move["finish"] - REGRIP_TIME
        if not move.get("eased"):
            ep.forces = fraction * self.forces(params, move["from"])
            ep.correct_forces()
            move["eased"], move["offsets"] = True, ep.pad_offsets()
        if place_at > ep.sim.time + 0.5 * ep.dt:  # a hold at the eased forces
            eased_for = ep.sim.time - move["start"]
            ep.hold(min(end, place_at) - ep.sim.time, max(TRANSIENT_TIME - eased_for, 0.0))
        # After the lift the eased grasp must carry the weight without a fingertip slipping.
        if ep.lifted_at is not None and ep.slipped(move["offsets"]):
            self.slipped = True
        if end <= place_at + 0.5 * ep.dt:
            return
        self._place(move["to"])
        self.theta, self.move, self.settled = move["to"], None, False
        ep.forces = self.forces(params, self.theta)
        for _ in range(self.regrip_corrections):
            ep.advance(self.regrip_settle)  # the pads take up the new contacts' loads
            ep.correct_forces()
        ep.advance(end - ep.sim.time)

    def _place(self, theta: float) -> None:
        """Put fingertips 2-3 on the sphere at ``theta``, their pads' normal deflection kept."""
        ep = self.episode
        sim, g = ep.sim, ep.gripper
        turn = theta - self.theta0
        ep.arm_angles = np.array([0.0, turn, -turn])
        centre = ep.in_hand()  # the sphere's centre relative to the pivot (the palm)
        r = self.radius
        q, _ = ep.control.pad_state()
        for p, sign in ((1, -1.0), (2, 1.0)):
            u = np.array([-math.cos(theta), 0.0, sign * math.sin(theta)])  # pivot to contact
            along = float(u @ centre)
            reach = along + math.sqrt(max(along**2 - centre @ centre + r * r, 0.0))
            sim.set_joint(g.body, g.arms[p], ep.arm_angles[p])
            # the finger advances inward from its start; its pad's tip is pad_tip further in
            finger = self.reach - q[p, 0] - g.pad_tip - reach
            sim.set_joint(g.body, g.fingers[p], finger)
        ep.control.hold_arms(ep.arm_angles)
        ep.control.set_axes(g.pad_axes(ep.arm_angles))
        ep.reseat((1, 2))
