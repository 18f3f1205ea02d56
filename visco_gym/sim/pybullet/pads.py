"""Viscoelastic pads in PyBullet: joint forces from the creep model's stiffness.

Each pad has four compliant joints (normal, two tangential, torsion; see
:mod:`visco_gym.sim.gripper`). Every physics step the controller reads their positions and
velocities in one call and applies, in one call with the other joint commands,
``f = -K q - c q'`` with ``K = (K_n, K_t, K_t, K_m)`` of the pad's contact at its current ages
(:func:`visco_gym.model.contact_stiffness`) and ``c = 2 zeta sqrt(K m)`` for a damping ratio
``zeta`` and the mass ``m`` the joint moves. Because the stiffness falls as the contact creeps,
a held load deflects the pad more and more: creep in the simulation is the model's.

The stiffness of a phase is known in advance (the ages are clocks), so an episode computes the
gains of all its steps in one vectorized call (:meth:`PadController.gains`) and the per-step
work is two PyBullet calls and a few multiplications: the simulation's own cost dominates.
"""

from __future__ import annotations

import numpy as np
import pybullet

from ...constants import GRAVITY
from ..gripper import Gripper


class PadController:
    """Control of a :class:`Gripper`: pad springs and fingers torqued, lift and arms held.

    Parameters
    ----------
    sim : Simulator
        The world the gripper was built in (or its ``client``, as before 0.2).
    gripper : Gripper
        The built gripper.
    damping_ratio : float
        Damping ratio of every pad joint.
    pad_inertia : float
        Moment of inertia (kg m^2) the torsion joint moves.
    """

    def __init__(
        self,
        sim,
        gripper: Gripper,
        damping_ratio: float = 0.7,
        pad_inertia: float = 1e-7,
    ):
        if not damping_ratio >= 0:
            raise ValueError(f"damping_ratio must be >= 0, got {damping_ratio!r}")
        # a Simulator, or (the form before 0.2) its PyBullet client
        self.client_id = sim.client_id if hasattr(sim, "client_id") else sim._client
        self.gripper = gripper
        self.body = gripper.body
        self.damping_ratio = float(damping_ratio)
        self.n_pads = len(gripper.fingers)
        # Mass moved by each joint of a pad chain (the links beyond it) and the torsion's inertia.
        m = gripper.pad_mass
        self.moved = np.array([4 * m, 3 * m, 2 * m, pad_inertia])
        self.set_axes(gripper.pad_axes())
        # One read per step covers what the control laws need: the pads.
        self.read_joints = gripper.pad_joints
        self.pad_offset = 0  # where the pads start in a read
        self._torque_joints: dict[tuple, list[int]] = {}

    def set_axes(self, axes) -> None:
        """Set the pads' world ``(normal, t1, t2)`` now (they turn with their arms).

        The model's pad is massless: the controller carries the pad links' own weight, so that
        the springs deflect under contact loads only (the torsion axis is the normal), and a
        torqued finger's weight along its axis, so that it presses with the commanded force.
        """
        support, finger_support = [], []
        finger_chain = self.gripper.finger_mass + 4 * self.gripper.pad_mass
        for normal, t1, t2 in axes:
            support += (self.moved * np.array([normal[2], t1[2], t2[2], 0.0]) * GRAVITY).tolist()
            finger_support.append(float(finger_chain * GRAVITY * normal[2]))
        self.support, self.finger_support = support, finger_support

    # --- gains ----------------------------------------------------------------------------------
    def gains(self, k_n, k_t, k_m) -> list[list[list[float]]]:
        """Per-step, per-pad gains ``(K_n, K_t, K_t, K_m, c_n, c_t1, c_t2, c_m)``.

        ``k_n``, ``k_t``, ``k_m`` (N/m, N/m, N m/rad) have shape (steps, pads); the damping
        gives every joint the same damping ratio.
        """
        k = np.stack(np.broadcast_arrays(k_n, k_t, k_t, k_m), axis=-1).astype(float)
        if k.ndim != 3 or k.shape[1] != self.n_pads:
            raise ValueError(
                f"stiffness must have shape (steps, {self.n_pads}), got {k.shape[:-1]}"
            )
        if not np.all(np.isfinite(k) & (k > 0)):
            raise ValueError("pad stiffness must be finite and > 0")
        c = 2.0 * self.damping_ratio * np.sqrt(k * self.moved)
        return np.concatenate([k, c], axis=-1).tolist()

    # --- one step -------------------------------------------------------------------------------
    def read(self) -> list:
        """Joint states of the pads (PyBullet's tuples)."""
        return pybullet.getJointStates(self.body, self.read_joints, physicsClientId=self.client_id)

    def torque_joints(self, torqued=()) -> list[int]:
        """Joints a :meth:`stepper` drives: the fingers ``torqued`` (indices), then the pads."""
        key = tuple(torqued)
        joints = self._torque_joints.get(key)
        if joints is None:
            g = self.gripper
            joints = self._torque_joints[key] = [*(g.fingers[i] for i in key), *g.pad_joints]
        return joints

    def stepper(self, torqued=()):
        """One physics step's control as a single call: ``apply(gains, finger_forces)``.

        ``apply`` reads the pads, applies their springs (``gains`` of the step, per pad) and the
        forces of the ``torqued`` fingers (N, inward, with their weight carried), and returns
        the states it read. Everything is bound once: this runs at every physics step.
        """
        torqued = tuple(torqued)
        joints = self.torque_joints(torqued)
        body, cid, read_joints = self.body, self.client_id, self.read_joints
        support, n_pads, offset = self.support, self.n_pads, self.pad_offset
        finger_support = [self.finger_support[i] for i in torqued]
        get, put, mode = (
            pybullet.getJointStates,
            pybullet.setJointMotorControlArray,
            pybullet.TORQUE_CONTROL,
        )

        def apply(gains, finger_forces=()):
            states = get(body, read_joints, physicsClientId=cid)
            out = [f + w for f, w in zip(finger_forces, finger_support, strict=True)]
            for p in range(n_pads):
                kn, kt1, kt2, km, cn, ct1, ct2, cm = gains[p]
                b, s = offset + 4 * p, 4 * p
                normal, tangent_1, tangent_2, torsion = states[b : b + 4]
                out += (
                    support[s] - kn * normal[0] - cn * normal[1],
                    support[s + 1] - kt1 * tangent_1[0] - ct1 * tangent_1[1],
                    support[s + 2] - kt2 * tangent_2[0] - ct2 * tangent_2[1],
                    support[s + 3] - km * torsion[0] - cm * torsion[1],
                )
            put(body, joints, mode, forces=out, physicsClientId=cid)
            return states

        return apply

    def hold_lift(self, height: float, max_force: float = 200.0) -> None:
        """Hold the palm at ``height`` (m above its start) with an implicit position motor."""
        self._position([self.gripper.lift], [float(height)], max_force)

    def hold_fingers(self, targets, which=None, max_force: float = 100.0) -> None:
        """Hold fingers (indices ``which``, default all) at joint positions ``targets`` (m).

        PyBullet's implicit position motor stays stable at stiffnesses far above what an
        explicit force law allows at 1 kHz.
        """
        which = range(self.n_pads) if which is None else which
        joints = [self.gripper.fingers[i] for i in which]
        self._position(joints, [float(targets[i]) for i in which], max_force)

    def release_fingers(self, which) -> None:
        """Switch off the position motors of fingers (indices) that will be torqued.

        A torque command adds to a joint's motor rather than replacing it, so a held finger
        must be released before force control.
        """
        joints = [self.gripper.fingers[i] for i in which]
        if joints:
            pybullet.setJointMotorControlArray(
                self.body,
                joints,
                pybullet.VELOCITY_CONTROL,
                forces=[0.0] * len(joints),
                physicsClientId=self.client_id,
            )

    def hold_arms(self, angles, max_force: float = 50.0) -> None:
        """Turn the fingers' arms to ``angles`` (rad; fingers without an arm are skipped)."""
        arms = [(a, float(angles[i])) for i, a in enumerate(self.gripper.arms) if a is not None]
        self._position([a for a, _ in arms], [x for _, x in arms], max_force)

    def _position(self, joints, targets, max_force: float) -> None:
        if joints:
            pybullet.setJointMotorControlArray(
                self.body,
                joints,
                pybullet.POSITION_CONTROL,
                targetPositions=targets,
                forces=[float(max_force)] * len(joints),
                physicsClientId=self.client_id,
            )

    # --- convenience ----------------------------------------------------------------------------
    def pad_state(self, states=None) -> tuple[np.ndarray, np.ndarray]:
        """Pad joint positions and velocities, shape (n_pads, 4): normal, t1, t2, torsion."""
        states = self.read() if states is None else states
        pads = states[self.pad_offset :]
        q = np.array([s[0] for s in pads]).reshape(self.n_pads, 4)
        v = np.array([s[1] for s in pads]).reshape(self.n_pads, 4)
        return q, v

    def apply(self, stiffness, finger_forces) -> tuple[np.ndarray, np.ndarray]:
        """One step's command at a constant ``stiffness`` ``(K_n, K_t, K_m)`` per pad.

        ``stiffness`` has shape (pads, 3); every finger is force controlled (``finger_forces``,
        N inward). Returns the pad state read.
        """
        k = np.asarray(stiffness, dtype=float).reshape(self.n_pads, 3)
        gains = self.gains(k[None, :, 0], k[None, :, 1], k[None, :, 2])[0]
        states = self.stepper(range(self.n_pads))(gains, [float(f) for f in finger_forces])
        return self.pad_state(states)
