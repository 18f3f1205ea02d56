"""One grasp episode in a simulated world: clocks, phases, fast-forward and measurements.

A :class:`GraspEpisode` drives a :class:`~visco_gym.sim.gripper.Gripper` holding one object.
The task's contact law gives the pads' stiffness from the fingers' grasp forces and the
contacts' ages (``t_n`` since the grasp closed, ``t_t`` since the lift); the episode knows
the clocks, so the stiffness of a whole phase is computed in one vectorized call before its
steps run. The scenes (:mod:`~visco_gym.sim.preload_scene`, :mod:`~visco_gym.sim.regrasp_scene`)
compose the phases into their tasks' timelines.

Fingers close under force control and are then held by stiff position motors, as the model's
contact springs assume (fixed bases: a purely force-controlled finger would give way to any
load along the pad normal). The model's grasp force is a constant load under which the pad
creeps, so each held finger advances as its pad's normal stiffness falls, by
``F (1 / K_n(t) - 1 / K_n(t_0))`` from where it pressed with ``F`` at ``t_0``: a feed-forward
of the creep that keeps the preload ``F`` without yielding to the object's loads.

Quasi-static fast-forward (:meth:`GraspEpisode.hold`): while the loads do not change, the
episode advances the ages analytically and moves the object by the change of the quasi-static
displacement ``K(t)^-1 w`` under its weight ``w`` (``K`` the grasp stiffness of the contacts
the simulation holds, :mod:`visco_gym.model.grasp`), the fingers by their creep feed-forward
and every pad with the object at its contact, then steps on for a short settling time.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..constants import GRAVITY
from ..model.backend import SCALAR
from ..model.grasp import planar_entries, planar_metrics, planar_solve
from ..tasks.base import StiffnessLaw
from .backend import Backend
from .gripper import Gripper

DROP_DISTANCE = 0.005  # m: an object this far below where the gripper took it has slipped out
MOTOR_UPDATE_STEPS = 10  # physics steps between updates of the motors' targets
JUMP_SETTLE_TIME = 0.03  # s stepped after every fast-forward jump
MIN_JUMP = 0.09  # s: shorter holds are stepped
# The pull test: slip is this much motion of the object over a pad, checked this often.
SLIP_DISTANCE = 2e-4  # m
SLIP_CHECK_TIME = 0.002  # s


class GraspEpisode:
    """Phases of one episode in ``sim``: close, hold, lift, move, perturb, pull, measure.

    Parameters
    ----------
    sim, gripper, obj
        The world (rebuilt for this episode; any :class:`~visco_gym.sim.backend.Backend`), the
        gripper in it and the object's body id.
    stiffness
        The task's contact law per pad (:meth:`~visco_gym.tasks.base.Task.contact_law`).
    forces
        Grasp force of each finger, N.
    mass
        Object mass, kg (its weight is the load of the fast-forward after the lift).
    fast_forward
        Advance holds analytically (:meth:`hold`).
    record
        Keep the time and the in-hand sag of every physics step (:meth:`trajectory`).
    """

    def __init__(
        self,
        sim: Backend,
        gripper: Gripper,
        obj: int,
        stiffness: StiffnessLaw,
        forces,
        mass: float,
        fast_forward: bool = True,
        record: bool = False,
    ):
        self.sim, self.gripper, self.obj = sim, gripper, obj
        self.object_name = next(name for name, body in sim.bodies.items() if body == obj)
        self.stiffness = stiffness
        self.forces = np.array(forces, dtype=float)
        self.mass = float(mass)
        self.fast_forward = bool(fast_forward)
        self.record = record
        self.control = sim.pad_controller(gripper)
        self.dt = sim.dt
        self.palm_start = sim.body_position(gripper.body)
        self.arm_angles = np.zeros(len(gripper.fingers))
        self.control.hold_arms(self.arm_angles)
        self.lift_target: Callable[[float], float] = lambda t: 0.0
        self.closed_at = sim.time
        self.lifted_at: float | None = None
        self.lift_position: np.ndarray | None = None  # in hand when the lift began
        self.hold_targets: np.ndarray | None = None  # where each finger pressed with F at t_0
        self.reference_k_n: np.ndarray | None = None  # K_n of each pad at t_0
        self.held = True
        self.frozen_at: float | None = None  # the contacts' clocks stand still since then
        self.turn_spring: dict | None = None  # the in-plane rolling stiffness (resist_turns)
        self.steps = 0
        self.pushing: list[float] | None = None  # the push on the object at the last frame (N)
        self.taken = self.in_hand()
        self._times: list[float] = []
        self._sag: list[float] = []
        self._k_n: list[float] = []  # pad 0's (the viscoelastic fingertip's) stiffness
        self._k_t: list[float] = []

    # --- clocks and measurements ----------------------------------------------------------------
    def ages(self, t: float | None = None) -> tuple[float, float]:
        """``(t_n, t_t)`` of the contacts at time ``t`` (now by default), s."""
        t = self.sim.time if t is None else t
        if self.frozen_at is not None:
            t = min(t, self.frozen_at)
        t_t = 0.0 if self.lifted_at is None else max(t - self.lifted_at, 0.0)
        return max(t - self.closed_at, 0.0), t_t

    def in_hand(self) -> np.ndarray:
        """Object position relative to the palm (m)."""
        palm_z = self.sim.joint_position(self.gripper.body, self.gripper.lift)
        position = self.sim.body_position(self.obj)
        return position - self.palm_start - np.array([0.0, 0.0, palm_z])

    def orientation(self) -> np.ndarray:
        """Object orientation quaternion (x, y, z, w)."""
        return self.sim.pose(self.object_name)[1]

    def sag(self, position: np.ndarray | None = None, since_lift: bool = False) -> float:
        """Downward in-hand displacement (m) since the grasp was taken or the lift began.

        ``position`` is an in-hand position (:meth:`in_hand`, now by default).
        """
        position = self.in_hand() if position is None else position
        reference = (
            self.lift_position if since_lift and self.lift_position is not None else self.taken
        )
        return float(reference[2] - position[2])

    def kept(self, position: np.ndarray | None = None) -> bool:
        """Return whether the object is still in the hand (sag below ``DROP_DISTANCE``)."""
        position = self.in_hand() if position is None else position
        return bool(position[2] - self.taken[2] > -DROP_DISTANCE)

    def vertical_deflection(self, q: np.ndarray, pad: int) -> float:
        """Return the vertical part of pad ``pad``'s tangential deflection (m, up positive).

        ``q``: the pads' joint positions (:meth:`~visco_gym.sim.backend.PadControl.pad_state`);
        the pad's tangent axes turn with its arm.
        """
        _, t1, t2 = self.gripper.pad_axes(self.arm_angles)[pad]
        return float(q[pad, 1] * t1[2] + q[pad, 2] * t2[2])

    def trajectory(self) -> dict:
        """Return recorded ``time`` (s) and in-hand ``sag`` (m) of every physics step."""
        return {
            "time": np.array(self._times),
            "sag": np.array(self._sag),
            "K_n": np.array(self._k_n),
            "K_t": np.array(self._k_t),
        }

    def _stiffness(self, forces: np.ndarray, times: np.ndarray):
        """``(K_n, K_t, K_m)``, each (steps, pads), at the forces (steps, pads) and times."""
        if self.frozen_at is not None:
            times = np.minimum(times, self.frozen_at)
        t_n = np.maximum(times - self.closed_at, 0.0)
        if self.lifted_at is None:
            t_t = np.zeros_like(times)
        else:
            t_t = np.maximum(times - self.lifted_at, 0.0)
        shape = forces.shape
        k = self.stiffness(np.maximum(forces, 1e-9), t_n[:, None], t_t[:, None])
        return tuple(np.broadcast_to(x, shape) for x in k)

    def resist_turns(self, inertia: float) -> None:
        """Resist the object's turn in the grasp plane with the pads' ``K_m`` (planar model).

        The planar grasp model (MODEL.md section 4, Eq. 21) gives each contact the stiffness
        ``K_m`` against the object's rotation about the plane's normal ``y``; the simulated
        pads' joints do not resist it (their torsion is about their normal, in the plane).
        With this on, every step puts the torque ``-(sum K_m) angle - c omega`` about ``y`` on
        the object, ``angle`` its turn since the contacts formed (this call, or
        :meth:`reseat`), ``c`` critical damping for its moment of inertia ``inertia``
        (kg m^2) about ``y``. The reaction on the pads, a couple that their stiff joint chains
        carry, is left out.
        """
        self.turn_spring = {"inertia": float(inertia), "reference": self.orientation()}

    def _turn_resistor(self) -> Callable:
        """Return ``resist(k_m)``: put the turn spring's torque on the object for the next step.

        Bound once per :meth:`advance` (this runs at every physics step of a held object).
        """
        spring = self.turn_spring
        # plain floats once: the reference moves only between advances (resist_turns, reseat)
        reference, inertia = tuple(map(float, spring["reference"])), spring["inertia"]
        orientation, angular_velocity, twist = self.sim.base_motion_functions(self.object_name)

        def resist(k_m: float) -> None:
            angle = turn_about_y(reference, orientation())
            omega = angular_velocity()[1]
            damping = 2.0 * math.sqrt(k_m * inertia)
            twist([0.0, -k_m * angle - damping * omega, 0.0])

        return resist

    def freeze(self) -> None:
        """Stop the contacts' clocks: the phases that follow take no time in the task's model.

        A task whose timeline treats a phase as instantaneous (Tactile Preload's close, lift and
        placement) plays it out with the ages, and so the pads' stiffness, standing still;
        :meth:`thaw` starts the clocks again where they stopped.
        """
        if self.frozen_at is None:
            self.frozen_at = self.sim.time

    def thaw(self) -> None:
        """Start the clocks :meth:`freeze` stopped; the ages go on from where they stood."""
        if self.frozen_at is None:
            return
        stood = self.sim.time - self.frozen_at
        self.closed_at += stood
        if self.lifted_at is not None:
            self.lifted_at += stood
        self.frozen_at = None

    # --- stepping -------------------------------------------------------------------------------
    def advance(
        self,
        duration: float,
        ramp: float | None = None,
        push: Callable | None = None,
        torqued=(),
        fractions=None,
        arm_path: Callable | None = None,
    ) -> None:
        """Step ``duration`` s.

        ``ramp``: every finger is torqued with its force rising over ``ramp`` s from the start
        of the episode. Otherwise the fingers in ``torqued`` (indices) are torqued with their
        force times ``fractions`` (per finger, default 1) and the others are held by position
        motors, advanced by the creep feed-forward. ``push(t)`` gives a world force (N) on the
        object's centre of mass; ``arm_path(t)`` the arms' target angles (rad).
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
        control = self.control
        torqued = list(range(len(self.forces))) if ramp else list(torqued)
        if torqued and not ramp:
            control.release_fingers(torqued)
        apply = control.stepper(torqued)
        held = [p for p in range(len(self.forces)) if p not in torqued]
        # the torqued fingers' forces at every step
        finger_forces = forces[:, torqued].tolist() if ramp else [target[torqued].tolist()] * n
        step = self.sim.step_function()
        resist = self._turn_resistor() if self.turn_spring is not None and self.held else None
        every, on_frame = self.sim.frame_hook or (0, None)
        first = self.steps
        for i, t in enumerate(times.tolist()):
            if on_frame is not None and (first + i) % every == 0:
                self.pushing = None if push is None else [float(x) for x in push(t)]
                on_frame(t)
            if i % MOTOR_UPDATE_STEPS == 0:  # the motors' targets move slowly
                control.hold_lift(self.lift_target(t))
                if held and not ramp:
                    targets = self._finger_targets(gains[i], self.hold_targets, self.reference_k_n)
                    control.hold_fingers(targets, held)
                if arm_path is not None:
                    self.arm_angles = np.asarray(arm_path(t), dtype=float)
                    control.hold_arms(self.arm_angles)
            apply(gains[i], finger_forces[i])
            if resist is not None:
                resist(sum(pad[3] for pad in gains[i]))
            if push is not None:
                self.sim.push(self.object_name, push(t))
            step()
            if self.record:
                self._times.append(t + self.dt)
                self._sag.append(self.sag())
                self._k_n.append(gains[i][0][0])
                self._k_t.append(gains[i][0][1])
        self.sim.time = float(times[-1] + self.dt)
        self.steps += n

    def _finger_targets(self, gains, base, reference_k_n) -> list[float]:
        """Held fingers' positions: the creep feed-forward ``F (1 / K_n - 1 / K_n(t_0))``."""
        return [
            b + f * (1.0 / pad[0] - 1.0 / k0)
            for b, f, pad, k0 in zip(base, self.forces, gains, reference_k_n, strict=True)
        ]

    def contacts(self) -> list:
        """Touching pads: ``[(pad, position rel. centre (3,), inward normal (x, z), N)]``."""
        sim = self.sim
        centre = sim.body_position(self.obj)
        out = []
        for p, link in enumerate(self.gripper.pad_links):
            points = sim.contacts(self.gripper.body, self.obj, link)
            f = np.array([point[2] for point in points])
            if len(points) == 0 or f.sum() <= 0:
                continue
            weights = f / f.sum()
            position = (weights[:, None] * np.array([pt[0] for pt in points])).sum(axis=0)
            normal = -(weights[:, None] * np.array([pt[1] for pt in points])).sum(axis=0)
            normal_xz = np.array([normal[0], normal[2]]) / math.hypot(normal[0], normal[2])
            out.append((p, position - centre, normal_xz, float(f.sum())))
        return out

    def _grasp_entries(self, contacts, k_n, k_t, k_m):
        rows = [
            (r[0], r[2], n[0], n[1], float(k_n[p]), float(k_t[p]), float(k_m[p]))
            for p, r, n, _ in contacts
        ]
        return planar_entries(rows, SCALAR)

    def jump(self, duration: float) -> None:
        """Fast-forward ``duration`` s at constant loads: the quasi-static pose at the new ages.

        After the lift the object moves by ``(K_new^-1 - K_old^-1) w`` under its weight ``w``
        (before it, the support carries the loads and it stays). Each held finger advances by
        its creep feed-forward, and each pad moves with the object at its contact.
        """
        sim, g = self.sim, self.gripper
        now = sim.time
        forces = self.forces[None, :]
        old = [k[0] for k in self._stiffness(forces, np.array([now]))]
        new = [k[0] for k in self._stiffness(forces, np.array([now + duration]))]
        contacts = self.contacts()
        d = np.zeros(3)
        if self.lifted_at is not None and len(contacts) >= 2:
            weight = (0.0, -self.mass * GRAVITY, 0.0)
            before = planar_solve(self._grasp_entries(contacts, *old), weight, xp=SCALAR)
            after = planar_solve(self._grasp_entries(contacts, *new), weight, xp=SCALAR)
            d = np.subtract(after, before)
        advance = self.forces * (1.0 / new[0] - 1.0 / old[0])  # each finger, inward
        q, _ = self.control.pad_state()
        axes = g.pad_axes(self.arm_angles)
        at = {p: r for p, r, _, _ in contacts}
        for p, (normal, t1, t2) in enumerate(axes):
            r = at.get(p, np.zeros(3))
            u = np.array([d[0] + d[2] * r[2], 0.0, d[1] - d[2] * r[0]])  # the contact's motion
            dq = np.array([u @ normal - advance[p], u @ t1, u @ t2, 0.0])
            for joint, value in zip(g.pad_joints[4 * p : 4 * p + 4], q[p] + dq, strict=True):
                sim.set_joint(g.body, joint, value)
            finger = g.fingers[p]
            sim.set_joint(g.body, finger, sim.joint_position(g.body, finger) + advance[p])
        sim.move_body(self.obj, (d[0], 0.0, d[1]), turn_y=float(d[2]))
        sim.set_joint(g.body, g.lift, sim.joint_position(g.body, g.lift))
        sim.time = now + duration
        if self.record:  # the jump's end: one point of the trajectory
            self._times.append(sim.time)
            self._sag.append(self.sag())
            self._k_n.append(float(new[0][0]))
            self._k_t.append(float(new[1][0]))

    def reseat(self, pads) -> None:
        """Fresh contacts for ``pads`` (indices): their tangential and torsion springs unloaded.

        What a fingertip that has slid into place and presses again starts from: the contact
        forms anew where the pad now is.
        """
        g = self.gripper
        for p in pads:
            for joint in g.pad_joints[4 * p + 1 : 4 * p + 4]:
                self.sim.set_joint(g.body, joint, 0.0)
        if self.turn_spring is not None:  # the turn counts from the fresh contacts
            self.turn_spring["reference"] = self.orientation()

    def correct_forces(self) -> None:
        """Move every finger at once to where its pad's spring gives its grasp force, and hold.

        The start ``t_0`` of the creep feed-forward.
        """
        g = self.gripper
        q, _ = self.control.pad_state()
        k_n = self._stiffness(self.forces[None, :], np.array([self.sim.time]))[0][0]
        self.hold_targets = np.array([self.sim.joint_position(g.body, j) for j in g.fingers])
        self.hold_targets += (self.forces - k_n * np.abs(q[:, 0])) / k_n
        self.reference_k_n = np.array(k_n, dtype=float)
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

    def lift(self, height: float, speed: float, smooth: bool = False) -> None:
        """Start the contacts' tangential clock and raise the palm by ``height`` m at ``speed``.

        ``smooth``: a minimum-jerk rise over ``height / speed`` s instead of a constant speed,
        whose start and stop jerk the object (a step in the palm's speed is an acceleration
        spike that the pads' friction may not carry); its peak acceleration is
        ``5.77 speed**2 / height``.
        """
        start = self.sim.time
        # the tangential clock starts now, or where the clocks stand when they are frozen
        self.lifted_at = start if self.frozen_at is None else self.frozen_at
        self.lift_position = self.in_hand()
        rise = height / speed

        def fraction(t: float) -> float:
            s = min(1.0, max(0.0, (t - start) / rise))  # the share of the rise's time
            return s * s * s * (10.0 + s * (6.0 * s - 15.0)) if smooth else s

        self.lift_target = lambda t: height * fraction(t)
        self.advance(rise)

    def perturb(self, push, duration: float, tolerance: dict) -> dict:
        """Push the object with ``push`` (N, world) for ``duration`` s: the perturbation test.

        Survived when the object is neither dropped nor moved (relative to the palm) beyond
        ``tolerance["translation"]`` m or turned beyond ``tolerance["rotation"]`` rad.
        """
        held_position, held_orientation = self.in_hand(), self.orientation()
        lifted = self.kept(held_position)
        moved, rotation, now = self.push_test(push, duration, (held_position, held_orientation))
        displacement = float(np.hypot(moved[0], moved[2]))
        dropped = not (lifted and self.kept(now) and self.held)
        return {
            "displacement": displacement,
            "rotation": rotation,
            "sag": self.sag(held_position, since_lift=True),
            "dropped": dropped,
            "survived": bool(
                not dropped
                and displacement <= tolerance["translation"]
                and rotation <= tolerance["rotation"]
            ),
            **({"G1": 0.0, "G2": 0.0, "G3": 0.0} if dropped else {}),
        }

    def push_test(self, push, duration: float, reference: tuple, ramp: float = 0.0) -> tuple:
        """Push the object (``push``, N, world): ramped over ``ramp`` s, held ``duration`` s.

        Returns how it moved in the hand, ``(moved, rotation, now)``: its displacement from
        ``reference`` (the ``(in_hand(), orientation())`` to measure from; m, a 3-vector), its
        turn (rad) and its position in the hand at the end. The perturbation test (a constant
        push from where the object is) and a placement's load (ramped, from the pose at the
        lift) both.
        """
        force = [float(x) for x in push]
        if ramp > 0:
            start = self.sim.time
            self.advance(ramp, push=lambda t: [min(1.0, (t - start) / ramp) * f for f in force])
        self.advance(duration, push=lambda t: force)
        now = self.in_hand()
        return now - reference[0], _angle_between(reference[1], self.orientation()), now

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
        """Return whether the object slid over a pad by more than ``SLIP_DISTANCE`` since then.

        ``reference`` is :meth:`pad_offsets` of the moment to compare with. The pads' elastic
        deflection moves pad and object together and does not count.
        """
        return bool(np.max(np.linalg.norm(self.pad_offsets() - reference, axis=1)) > SLIP_DISTANCE)

    def pad_offsets(self) -> np.ndarray:
        """Object position relative to each pad link (m), shape (pads, 3)."""
        position = self.sim.body_position(self.obj)
        return position - self.sim.link_positions(self.gripper.body, self.gripper.pad_links)

    def measure(self) -> dict:
        """G1-G3 of the grasp the simulation holds: contacts from PyBullet, K from the model.

        Each pad's contact points give its position, inward normal and normal force; the
        task's contact law gives its stiffness at that force and the current ages. Fewer than
        two touching pads hold nothing (``held`` False, G = 0).
        """
        t_n, t_t = self.ages()
        contacts = self.contacts()
        forces = np.zeros(len(self.forces))
        for p, _, _, f in contacts:
            forces[p] = f
        self.held = len(contacts) >= 2
        state = {"t_n": t_n, "t_t": t_t, "contact_forces": forces.tolist()}
        if not self.held:  # the object is no longer held between the pads
            return {**state, "G1": 0.0, "G2": 0.0, "G3": 0.0, "held": False}
        k = [x[0] for x in self.stiffness(np.maximum(forces, 1e-9)[None, :], t_n, t_t)]
        g1, g2, g3 = planar_metrics(self._grasp_entries(contacts, *k), xp=SCALAR)
        return {**state, "G1": g1, "G2": g2, "G3": g3, "held": True}


def turn_about_y(reference, now) -> float:
    """Return the rotation (rad) about the world's ``+y`` from ``reference`` to ``now``.

    Quaternions ``(x, y, z, w)``; the ``y`` part of ``now * conj(reference)`` as an angle:
    the turn in the x-z plane.
    """
    # plain floats (this runs at every physics step of a held object, on PyBullet's tuples:
    # no array on the way)
    qx, qy, qz, qw = map(float, now)
    rx, ry, rz, rw = map(float, reference)
    w = qw * rw + qx * rx + qy * ry + qz * rz
    y = -qw * ry + qy * rw - qz * rx + qx * rz
    if w < 0.0:  # the same rotation, the short way round
        w, y = -w, -y
    return 2.0 * math.atan2(y, w)


def _angle_between(q1: np.ndarray, q2: np.ndarray) -> float:
    """Rotation angle (rad) between two unit quaternions."""
    return float(2.0 * math.acos(min(1.0, abs(float(np.dot(q1, q2))))))
