"""The Preload task played out in PyBullet: close, preload, lift, hold, perturbation test.

The scene is rebuilt for every episode (:meth:`Simulator.reset_world`), so episodes do not
share solver state. Every physics step the pads' stiffness comes from the creep model at the
contacts' current ages (:func:`visco_gym.model.contact.stiffness_from_g`), so a held load makes
the object sink as K_t falls. The grasp metrics are computed from the contacts the simulation
reports (positions, normals, normal forces), and the perturbation test is physical: a force on
the object for ``perturbation.duration``, survived when the object stays within the tolerance
of where it was held.
"""

from __future__ import annotations

import math

import numpy as np

from ..model._backend import SCALAR
from ..model.grasp import planar_entries, planar_metrics
from ..tasks.common import TORSION_FRICTION_FACTOR
from ..tasks.preload import PreloadTask
from .gripper import FingerSpec, build_gripper
from .pads import PadController
from .simulator import GRAVITY, Simulator

OBJECT_HALF_DEPTH = 0.03  # m, along y
OBJECT_HALF_HEIGHT = 0.05  # m
LIFT_HEIGHT = 0.03  # m
LIFT_SPEED = 0.1  # m/s
CLOSING_TIME = 0.05  # s to ramp the grasp force
SETTLE_TIME = 0.05  # s after each phase change
DROP_DISTANCE = 0.005  # m: an object this far below where the gripper took it has slipped out
# Fingers close under force control, then are held in position by a stiff motor whose target
# slowly follows the grasp force: the force is kept over seconds while a brief perturbation
# meets a rigid finger, as the model's contact springs assume (a purely force-controlled finger
# would give way to any push along the pad normal).
FORCE_FOLLOW_TIME = 0.5  # s, time constant of the slow force loop


class PreloadScene:
    """Runs Preload episodes in its own :class:`Simulator`."""

    def __init__(self, task: PreloadTask, gui: bool = False):
        self.task = task
        timing = task.config["timing"]
        self.sim = Simulator(dt=timing["physics_dt"], gui=gui)
        self.steps = 0  # physics steps taken in the last episode

    def close(self) -> None:
        self.sim.close()

    # --- the model's pads -----------------------------------------------------------------------
    def _stiffness(self, params: dict, force: float, t_n: float, t_t: float):
        """(K_n, K_t, K_m, a) of each pad: the task's contact law (a force of 0 while closing)."""
        return self.task.pad_stiffness(params, max(force, 1e-9), t_n, t_t, SCALAR)

    # --- an episode -----------------------------------------------------------------------------
    def build(self, params: dict, offset: float = 0.0, force: float = 5.0):
        """A fresh world: ground, the episode's object, the open gripper at the grasp height."""
        sim = self.sim
        sim.reset_world()
        w, mass = params["half_width"], params["mass"]
        sim.add_ground(friction=0.5)
        obj = sim.add_box(
            "object",
            (w, OBJECT_HALF_DEPTH, OBJECT_HALF_HEIGHT),
            mass,
            (0, 0, OBJECT_HALF_HEIGHT),
            params["friction"],
        )
        gap = 0.005  # the pad's tip starts 2 mm from the side: a gentle first contact
        gripper = build_gripper(
            sim,
            (0.0, 0.0, OBJECT_HALF_HEIGHT + offset),
            [FingerSpec((w + gap, 0, 0), (-1, 0, 0)), FingerSpec((-w - gap, 0, 0), (1, 0, 0))],
            pad_radius=self.task.config["fingertip_radius"],
            pad_friction=1.0,
        )
        sim.only_touch(gripper.body, gripper.pad_links, "object")
        # A sphere pad touches at one point, which transmits no torque about the normal by
        # itself; a soft contact does, up to (3 pi / 16) mu a N (Hertz pressure). Bullet takes
        # the product of the two bodies' spinning frictions: 1 on the pads, the length here.
        _, _, _, a = self._stiffness(params, force, 0.0, 0.0)
        spinning = TORSION_FRICTION_FACTOR * params["friction"] * a
        sim.client.changeDynamics(obj, -1, spinningFriction=spinning)
        for link in gripper.pad_links:
            sim.client.changeDynamics(gripper.body, link, spinningFriction=1.0)
        return obj, gripper

    def run(self, params: dict, preload: float, offset: float, force: float) -> dict:
        """Play one episode; returns the state at the test (as the analytic ``evaluate``)."""
        sim = self.sim
        obj, gripper = self.build(params, offset, force)
        mass = params["mass"]
        control = PadController(sim.client, gripper)
        client, body = sim.client, gripper.body
        dt = sim.dt
        self.steps = 0
        clock = {"closed_at": None, "lifted_at": None}

        hold = {"targets": None}

        def advance(duration: float, lift_target, carried: float) -> None:
            for _ in range(max(1, round(duration / dt))):
                t = sim.time
                closing = min(1.0, t / CLOSING_TIME)
                f = force * closing
                t_n = t if clock["closed_at"] is None else t - clock["closed_at"]
                t_t = 0.0 if clock["lifted_at"] is None else t - clock["lifted_at"]
                k_n, k_t, k_m, _ = self._stiffness(params, f, max(t_n, 0.0), max(t_t, 0.0))
                q_lift, v_lift = client.getJointState(body, gripper.lift)[:2]
                lift_force = (
                    3000.0 * (lift_target(t) - q_lift)
                    - 150.0 * v_lift
                    + GRAVITY * (gripper.moving_mass + carried)
                )
                if hold["targets"] is None:
                    control.apply([[k_n, k_t, k_m]] * 2, lift_force, finger_forces=[f, f])
                else:
                    # The pad's normal spring force tells the grasp force; move the hold to keep it.
                    q_pads, _ = control.pad_state()
                    measured = k_n * np.abs(q_pads[:, 0])
                    hold["targets"] += (dt / FORCE_FOLLOW_TIME) * (f - measured) / k_n
                    control.apply([[k_n, k_t, k_m]] * 2, lift_force, finger_targets=hold["targets"])
                sim.step()
                self.steps += 1

        def relative_position() -> np.ndarray:
            palm = client.getLinkState(body, gripper.lift, computeForwardKinematics=True)[0]
            return sim.pose("object")[0] - np.array(palm)

        taken = relative_position()
        clock["closed_at"] = 0.0
        advance(CLOSING_TIME + SETTLE_TIME, lambda t: 0.0, 0.0)
        hold["targets"] = np.array([client.getJointState(body, j)[0] for j in gripper.fingers])
        advance(preload, lambda t: 0.0, 0.0)
        lift_start = sim.time
        clock["lifted_at"] = lift_start
        rise = LIFT_HEIGHT / LIFT_SPEED
        lift_path = lambda t: LIFT_HEIGHT * min(1.0, max(0.0, (t - lift_start) / rise))  # noqa: E731
        advance(rise + params["hold_time"], lift_path, mass)

        # The state at the test, from the contacts the simulation reports.
        held_position = relative_position()
        lifted = held_position[2] - taken[2] > -DROP_DISTANCE
        t_n, t_t = sim.time - clock["closed_at"], sim.time - clock["lifted_at"]
        state = self._measured_metrics(params, gripper, obj, t_n, t_t)

        # The perturbation: a force at the centre of mass for its duration.
        direction = params["direction"]
        push = params["magnitude"] * np.array([math.cos(direction), 0.0, math.sin(direction)])
        duration = self.task.config["perturbation"]["duration"]
        for _ in range(max(1, round(duration / dt))):
            sim.push("object", push)
            advance(dt, lift_path, mass)
        moved = relative_position() - held_position
        kept = relative_position()[2] - taken[2] > -DROP_DISTANCE
        displacement = float(np.hypot(moved[0], moved[2]))
        tolerance = self.task.config["tolerance"]["translation"]
        dropped = not (lifted and kept and state["held"])
        if dropped:  # as in the twin: a dropped object has no grasp left to score
            state.update({"G1": 0.0, "G2": 0.0, "G3": 0.0})
        state.update(
            {
                "t_n": t_n,
                "t_t": t_t,
                "t_m": 0.0,
                "displacement": displacement,
                "dropped": dropped,
                "survived": bool(not dropped and displacement <= tolerance),
                "physics_steps": self.steps,
            }
        )
        return state

    def _measured_metrics(self, params, gripper, obj, t_n: float, t_t: float) -> dict:
        """G1-G3 of the grasp the simulation holds: contacts from PyBullet, K from the model."""
        client = self.sim.client
        centre = self.sim.pose("object")[0]
        contacts, normal_forces = [], []
        for link in gripper.pad_links:
            points = client.getContactPoints(gripper.body, obj, link, -1)
            forces = np.array([p[9] for p in points])
            if len(points) == 0 or forces.sum() <= 0:
                continue
            weights = forces / forces.sum()
            position = (weights[:, None] * np.array([p[6] for p in points])).sum(axis=0) - centre
            normal = -(weights[:, None] * np.array([p[7] for p in points])).sum(axis=0)  # inward
            normal_xz = np.array([normal[0], normal[2]])
            normal_xz /= np.linalg.norm(normal_xz)
            f_n = float(forces.sum())
            k_n, k_t, k_m, _ = self._stiffness(params, f_n, t_n, t_t)
            contacts.append((position[0], position[2], normal_xz[0], normal_xz[1], k_n, k_t, k_m))
            normal_forces.append(f_n)
        if len(contacts) < 2:  # the object is no longer held between the pads
            return {"G1": 0.0, "G2": 0.0, "G3": 0.0, "contact_forces": normal_forces, "held": False}
        g1, g2, g3 = planar_metrics(planar_entries(contacts, SCALAR), xp=SCALAR)
        return {"G1": g1, "G2": g2, "G3": g3, "contact_forces": normal_forces, "held": True}
