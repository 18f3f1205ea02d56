"""One grasp episode in a simulated world: clocks, phases, fast-forward and measurements.

A :class:`GraspEpisode` drives a :class:`~visco_gym.sim.gripper.Gripper` holding one object.
The task's contact law gives the pads' stiffness from the fingers' grasp forces and the
contacts' ages (``t_n`` since the grasp closed, ``t_t`` since the lift); the episode knows
the clocks, so the stiffness of a whole phase is computed in one vectorized call before its
steps run. The scenes (:mod:`~visco_gym.sim.preload_scene`, :mod:`~visco_gym.sim.regrasp_scene`)
compose the phases into their tasks' timelines.

Fingers close under force control and are then held by stiff position motors whose targets
slowly follow the grasp force: the force is kept over seconds while a brief perturbation meets
a rigid finger, as the model's contact springs assume (a purely force-controlled finger would
give way to any push along the pad normal).

Quasi-static fast-forward (:meth:`GraspEpisode.hold`): while the loads do not change, the
episode advances the ages analytically and puts every pad where its spring carries the same
load at the new stiffness (``q' = q K / K'``), moves the fingers and the object with the pads,
and steps on for a short settling time in which the contacts share the loads out again.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pybullet

from ..model._backend import SCALAR
from ..model.grasp import planar_entries, planar_metrics
from .gripper import Gripper
from .pads import PadController
from .simulator import Simulator

DROP_DISTANCE = 0.005  # m: an object this far below where the gripper took it has slipped out
FORCE_FOLLOW_TIME = 0.5  # s, time constant of the slow force loop of held fingers
FORCE_LOOP_STEPS = 10  # physics steps between updates of the slow force loop
JUMP_SETTLE_TIME = 0.03  # s stepped after every fast-forward jump
MIN_JUMP = 0.09  # s: shorter holds are stepped
# The pull test: slip is this much motion of the object over a pad, checked this often.
SLIP_DISTANCE = 2e-4  # m
SLIP_CHECK_TIME = 0.002  # s

# stiffness(forces (n, pads) N, t_n (n,) s, t_t (n,) s) -> (K_n, K_t, K_m), each (n, pads)
StiffnessLaw = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple]


class GraspEpisode:
    """Phases of one episode in ``sim``: close, hold, lift, move, perturb, pull, measure.

    Parameters
    ----------
    sim, gripper, obj
        The world (rebuilt for this episode), the gripper in it and the object's body id.
    stiffness
        The task's contact law per pad (see ``StiffnessLaw``).
    forces
        Grasp force of each finger, N.
    fast_forward
        Advance holds analytically (:meth:`hold`).
    record
        Keep the time and the in-hand sag of every physics step (:meth:`trajectory`).
    """

    def __init__(
        self,
        sim: Simulator,
        gripper: Gripper,
        obj: int,
        stiffness: StiffnessLaw,
        forces,
        fast_forward: bool = True,
        record: bool = False,
    ):
        self.sim, self.gripper, self.obj = sim, gripper, obj
        self.stiffness = stiffness
        self.forces = np.array(forces, dtype=float)
        self.fast_forward = bool(fast_forward)
        self.record = record
        self.control = PadController(sim.client, gripper)
        self.cid = sim.client._client
        self.dt = sim.dt
        self.palm_start = np.array(sim.client.getBasePositionAndOrientation(gripper.body)[0])
        self.arm_angles = np.zeros(len(gripper.fingers))
        self.control.hold_arms(self.arm_angles)
        self.lift_target: Callable[[float], float] = lambda t: 0.0
        self.closed_at = sim.time
        self.lifted_at: float | None = None
        self.hold_targets: np.ndarray | None = None
        self.held = True
        self.steps = 0
        self.taken = self.in_hand()
        self._times: list[float] = []
        self._sag: list[float] = []

    # --- clocks and measurements ----------------------------------------------------------------
    def ages(self, t: float | None = None) -> tuple[float, float]:
        """``(t_n, t_t)`` of the contacts at time ``t`` (now by default), s."""
        t = self.sim.time if t is None else t
        t_t = 0.0 if self.lifted_at is None else max(t - self.lifted_at, 0.0)
        return max(t - self.closed_at, 0.0), t_t

    def in_hand(self) -> np.ndarray:
        """Object position relative to the palm (m)."""
        c = self.sim.client
        palm_z = c.getJointState(self.gripper.body, self.gripper.lift)[0]
        position = np.array(c.getBasePositionAndOrientation(self.obj)[0])
        return position - self.palm_start - np.array([0.0, 0.0, palm_z])

    def orientation(self) -> np.ndarray:
        return np.array(self.sim.client.getBasePositionAndOrientation(self.obj)[1])

    def sag(self) -> float:
        """Downward in-hand displacement since the grasp was taken (m)."""
        return float(self.taken[2] - self.in_hand()[2])

    def kept(self, position: np.ndarray | None = None) -> bool:
        """The object has not slipped out of the hand (sag below ``DROP_DISTANCE``)."""
        position = self.in_hand() if position is None else position
        return bool(position[2] - self.taken[2] > -DROP_DISTANCE)

    def trajectory(self) -> dict:
        """Recorded ``time`` (s) and in-hand ``sag`` (m) of every physics step."""
        return {"time": np.array(self._times), "sag": np.array(self._sag)}

    def _stiffness(self, forces: np.ndarray, times: np.ndarray):
        """``(K_n, K_t, K_m)``, each (steps, pads), at the forces (steps, pads) and times."""
        t_n = np.maximum(times - self.closed_at, 0.0)
        if self.lifted_at is None:
            t_t = np.zeros_like(times)
        else:
            t_t = np.maximum(times - self.lifted_at, 0.0)
        shape = forces.shape
        k = self.stiffness(np.maximum(forces, 1e-9), t_n[:, None], t_t[:, None])
        return tuple(np.broadcast_to(x, shape) for x in k)

    # --- stepping -------------------------------------------------------------------------------
    def advance(
        self,
        duration: float,
        ramp: float | None = None,
        push: Callable | None = None,
        torqued=(),
        fractions=None,
        arm_path: Callable | None = None,
        follow: bool = True,
    ) -> None:
        """Step ``duration`` s.

        ``ramp``: every finger is torqued with its force rising over ``ramp`` s from the start
        of the episode. Otherwise the fingers in ``torqued`` (indices) are torqued with their
        force times ``fractions`` (per finger, default 1) and the others are held by position
        motors whose targets follow their forces. ``push(t)`` gives a world force (N) on the
        object's centre of mass; ``arm_path(t)`` the arms' target angles (rad). ``follow``
        False freezes the held fingers' force loop: a brief push meets fingers that stay put.
        """
        n = max(1, round(duration / self.dt))
        times = self.sim.time + self.dt * np.arange(n)
        scale = np.ones(len(self.forces)) if fractions is None else np.asarray(fractions, float)
        target = self.forces * scale
        if ramp:
            forces = target * np.minimum(1.0, (times - self.closed_at) / ramp)[:, None]
        else:
            forces = np.broadcast_to(target, (n, len(target)))
        gains = self.control.gains(*self._stiffness(forces, times))
        control, cid, obj = self.control, self.cid, self.obj
        torqued = list(range(len(self.forces))) if ramp else list(torqued)
        joints = control.torque_joints(torqued)
        if torqued and not ramp:
            control.release_fingers(torqued)
        held = [p for p in range(len(self.forces)) if p not in torqued]
        gain = FORCE_LOOP_STEPS * self.dt / FORCE_FOLLOW_TIME
        pad_at = [control.pad_offset + 4 * p for p in held]
        torqued_forces = target[torqued].tolist()
        step = pybullet.stepSimulation
        for i, t in enumerate(times.tolist()):
            states = control.read()
            if i % FORCE_LOOP_STEPS == 0:
                control.hold_lift(self.lift_target(t))
            if ramp:
                torqued_forces = forces[i].tolist()
            elif follow and held and i % FORCE_LOOP_STEPS == 0:
                # The pads' normal springs tell the grasp force; move the hold to keep it.
                for p, at in zip(held, pad_at, strict=True):
                    k_n = gains[i][p][0]
                    measured = k_n * abs(states[at][0])
                    self.hold_targets[p] += gain * (target[p] - measured) / k_n
                control.hold_fingers(self.hold_targets, held)
            if arm_path is not None and i % FORCE_LOOP_STEPS == 0:
                self.arm_angles = np.asarray(arm_path(t), dtype=float)
                control.hold_arms(self.arm_angles)
            control.command(joints, gains[i], states, torqued, torqued_forces)
            if push is not None:
                position = pybullet.getBasePositionAndOrientation(obj, physicsClientId=cid)[0]
                pybullet.applyExternalForce(
                    obj, -1, push(t), position, pybullet.WORLD_FRAME, physicsClientId=cid
                )
            step(physicsClientId=cid)
            if self.record:
                self._times.append(t + self.dt)
                self._sag.append(self.sag())
        self.sim.time = float(times[-1] + self.dt)
        self.steps += n

    def jump(self, duration: float) -> None:
        """Fast-forward ``duration`` s at constant loads: the quasi-static pose at the new ages.

        Each pad spring keeps its load, so its deflection scales with the stiffness ratio. The
        fingers move with their pads' normal deflection (the pad surface stays on the object)
        and the object with the pads' tangential deflection (weighted by their stiffness).
        """
        c, g = self.sim.client, self.gripper
        now = self.sim.time
        forces = self.forces[None, :]
        old = np.array(self._stiffness(forces, np.array([now])))[:, 0]  # (3, pads)
        new = np.array(self._stiffness(forces, np.array([now + duration])))[:, 0]
        ratio = (old / new)[[0, 1, 1, 2]].T  # (pads, 4)
        q, _ = self.control.pad_state()
        q_new = q * ratio
        moved, weights = [], []
        for p, (_normal, t1, t2) in enumerate(g.pad_axes(self.arm_angles)):
            d = q_new[p] - q[p]
            moved.append(d[1] * t1 + d[2] * t2)
            weights.append(new[1, p])
            for joint, value in zip(g.pad_joints[4 * p : 4 * p + 4], q_new[p], strict=True):
                c.resetJointState(g.body, joint, float(value), 0.0)
            finger = g.fingers[p]
            shift = -d[0]  # the pad's surface stays where it is
            c.resetJointState(g.body, finger, c.getJointState(g.body, finger)[0] + shift, 0.0)
            if self.hold_targets is not None:
                self.hold_targets[p] += shift
        position, orientation = c.getBasePositionAndOrientation(self.obj)
        shift = np.average(moved, axis=0, weights=weights)
        c.resetBasePositionAndOrientation(self.obj, list(np.array(position) + shift), orientation)
        c.resetBaseVelocity(self.obj, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
        c.resetJointState(g.body, g.lift, c.getJointState(g.body, g.lift)[0], 0.0)
        self.sim.time = now + duration

    def reseat(self, pads) -> None:
        """Fresh contacts for ``pads`` (indices): their tangential and torsion springs unloaded.

        What a fingertip that has slid into place and presses again starts from: the contact
        forms anew where the pad now is.
        """
        c, g = self.sim.client, self.gripper
        for p in pads:
            for joint in g.pad_joints[4 * p + 1 : 4 * p + 4]:
                c.resetJointState(g.body, joint, 0.0, 0.0)

    def correct_forces(self) -> None:
        """Move every held finger at once to where its pad's spring gives its grasp force."""
        c, g = self.sim.client, self.gripper
        q, _ = self.control.pad_state()
        k_n = self._stiffness(self.forces[None, :], np.array([self.sim.time]))[0][0]
        self.hold_targets = np.array([c.getJointState(g.body, j)[0] for j in g.fingers])
        self.hold_targets += (self.forces - k_n * np.abs(q[:, 0])) / k_n
        self.control.hold_fingers(self.hold_targets)

    # --- phases ---------------------------------------------------------------------------------
    def close(self, ramp: float, settle: float) -> None:
        """Close every finger under a force ramped over ``ramp`` s, settle, then hold them."""
        self.advance(ramp + settle, ramp=ramp)
        self.correct_forces()

    def hold(self, duration: float, transient: float = 0.0) -> None:
        """Hold at constant loads: stepped, or fast-forwarded after ``transient`` s."""
        skip = duration - transient - JUMP_SETTLE_TIME
        if not self.fast_forward or skip < MIN_JUMP:
            if duration > 0:
                self.advance(duration)
            return
        if transient > 0:
            self.advance(transient)
        self.jump(skip)
        self.advance(JUMP_SETTLE_TIME)

    def lift(self, height: float, speed: float) -> None:
        """Start the contacts' tangential clock and raise the palm by ``height`` m at ``speed``."""
        start = self.lifted_at = self.sim.time
        rise = height / speed
        self.lift_target = lambda t: height * min(1.0, max(0.0, (t - start) / rise))
        self.advance(rise)

    def perturb(self, push, duration: float, tolerance: dict) -> dict:
        """Push the object with ``push`` (N, world) for ``duration`` s: the perturbation test.

        Survived when the object is neither dropped nor moved (relative to the palm) beyond
        ``tolerance["translation"]`` m or turned beyond ``tolerance["rotation"]`` rad.
        """
        held_position, held_orientation = self.in_hand(), self.orientation()
        lifted = self.kept(held_position)
        force = [float(x) for x in push]
        self.advance(duration, push=lambda t: force, follow=False)
        now = self.in_hand()
        moved = now - held_position
        rotation = _angle_between(held_orientation, self.orientation())
        displacement = float(np.hypot(moved[0], moved[2]))
        dropped = not (lifted and self.kept(now) and self.held)
        return {
            "displacement": displacement,
            "rotation": rotation,
            "sag": float(self.taken[2] - held_position[2]),
            "dropped": dropped,
            "survived": bool(
                not dropped
                and displacement <= tolerance["translation"]
                and rotation <= tolerance["rotation"]
            ),
            **({"G1": 0.0, "G2": 0.0, "G3": 0.0} if dropped else {}),
        }

    def pull(self, rate: float, limit: float) -> float:
        """Ramp a downward force on the object until it slips; the force then (N).

        Slip is motion of the object relative to a pad's surface (``SLIP_DISTANCE``), not the
        pads' elastic deflection, which grows with the force as ``F / sum K_t``. ``inf`` when
        the grasp still holds at ``limit`` N.
        """
        start = self.sim.time
        reference = self.pad_offsets()
        while True:
            pulled = rate * (self.sim.time - start)
            if pulled > limit:
                return math.inf
            self.advance(SLIP_CHECK_TIME, push=lambda t: [0.0, 0.0, -rate * (t - start)])
            if self.slipped(reference):
                return pulled

    def slipped(self, reference: np.ndarray) -> bool:
        """The object has slid over a pad by more than ``SLIP_DISTANCE`` since ``reference``.

        ``reference`` is :meth:`pad_offsets` of the moment to compare with. The pads' elastic
        deflection moves pad and object together and does not count.
        """
        return bool(np.max(np.linalg.norm(self.pad_offsets() - reference, axis=1)) > SLIP_DISTANCE)

    def pad_offsets(self) -> np.ndarray:
        """Object position relative to each pad link (m), shape (pads, 3)."""
        c = self.sim.client
        position = np.array(c.getBasePositionAndOrientation(self.obj)[0])
        pads = c.getLinkStates(self.gripper.body, self.gripper.pad_links)
        return position - np.array([p[4] for p in pads])

    def measure(self) -> dict:
        """G1-G3 of the grasp the simulation holds: contacts from PyBullet, K from the model.

        Each pad's contact points give its position, inward normal and normal force; the
        task's contact law gives its stiffness at that force and the current ages. Fewer than
        two touching pads hold nothing (``held`` False, G = 0).
        """
        client = self.sim.client
        centre = np.array(client.getBasePositionAndOrientation(self.obj)[0])
        t_n, t_t = self.ages()
        geometry, forces = [], np.zeros(len(self.forces))
        for p, link in enumerate(self.gripper.pad_links):
            points = client.getContactPoints(self.gripper.body, self.obj, link, -1)
            f = np.array([point[9] for point in points])
            if len(points) == 0 or f.sum() <= 0:
                continue
            weights = f / f.sum()
            position = (weights[:, None] * np.array([pt[6] for pt in points])).sum(axis=0)
            normal = -(weights[:, None] * np.array([pt[7] for pt in points])).sum(axis=0)
            normal_xz = np.array([normal[0], normal[2]]) / math.hypot(normal[0], normal[2])
            geometry.append((p, position - centre, normal_xz))
            forces[p] = f.sum()
        self.held = len(geometry) >= 2
        state = {"t_n": t_n, "t_t": t_t, "contact_forces": forces.tolist()}
        if not self.held:  # the object is no longer held between the pads
            return {**state, "G1": 0.0, "G2": 0.0, "G3": 0.0, "held": False}
        k_n, k_t, k_m = (x[0] for x in self.stiffness(np.maximum(forces, 1e-9)[None, :], t_n, t_t))
        contacts = [
            (r[0], r[2], n[0], n[1], float(k_n[p]), float(k_t[p]), float(k_m[p]))
            for p, r, n in geometry
        ]
        g1, g2, g3 = planar_metrics(planar_entries(contacts, SCALAR), xp=SCALAR)
        return {**state, "G1": g1, "G2": g2, "G3": g3, "held": True}


def _angle_between(q1: np.ndarray, q2: np.ndarray) -> float:
    """Rotation angle (rad) between two unit quaternions."""
    return float(2.0 * math.acos(min(1.0, abs(float(np.dot(q1, q2))))))
