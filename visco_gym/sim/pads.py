"""Viscoelastic pads in the simulation: joint forces from the creep model's stiffness.

Each pad has four compliant joints (normal, two tangential, torsion; see
:mod:`visco_gym.sim.gripper`). Every physics step the controller reads their positions and
velocities in one call and applies, in one call with the other joint commands,
``f = -K q - c q'`` with ``K = (K_n, K_t, K_t, K_m)`` of the pad's contact at its current ages
(:func:`visco_gym.model.contact_stiffness`) and ``c = 2 zeta sqrt(K m)`` for a damping ratio
``zeta`` and the mass ``m`` the joint moves. Because the stiffness falls as the contact creeps,
a held load deflects the pad more and more: creep in the simulation is the model's.
"""

from __future__ import annotations

import numpy as np
import pybullet

from .gripper import Gripper
from .simulator import GRAVITY


class PadController:
    """Torque control of the lift, the fingers and the pads of a :class:`Gripper`."""

    def __init__(
        self,
        client,
        gripper: Gripper,
        damping_ratio: float = 0.7,
        pad_mass: float = 0.01,
        pad_inertia: float = 1e-7,
    ):
        if not damping_ratio >= 0:
            raise ValueError(f"damping_ratio must be >= 0, got {damping_ratio!r}")
        self.client = client
        self.gripper = gripper
        self.joints = gripper.joints
        self.pad_joints = gripper.pad_joints
        self.damping_ratio = float(damping_ratio)
        n_pads = len(gripper.fingers)
        # Mass moved by each joint of a pad chain (links beyond it) and the torsion's inertia.
        pad_mass = gripper.pad_mass
        self.moved = np.tile([4 * pad_mass, 3 * pad_mass, 2 * pad_mass, pad_inertia], n_pads)
        self.n_pads = n_pads
        # The model's pad is massless: carry the pad links' own weight so that the springs
        # deflect under contact loads only (prismatic joints; the torsion axis is the normal).
        up = []
        for spec_normal, (t1, t2) in zip(self._normals(gripper), gripper.tangents, strict=True):
            up += [spec_normal[2], t1[2], t2[2], 0.0]
        self.weight_support = self.moved * np.array(up) * GRAVITY
        self.weight_support[3::4] = 0.0

    @staticmethod
    def _normals(gripper: Gripper) -> list[np.ndarray]:
        return [np.cross(t1, t2) for t1, t2 in gripper.tangents]

    def pad_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Pad joint positions and velocities, shape (n_pads, 4): normal, t1, t2, torsion."""
        states = self.client.getJointStates(self.gripper.body, self.pad_joints)
        q = np.array([s[0] for s in states]).reshape(self.n_pads, 4)
        v = np.array([s[1] for s in states]).reshape(self.n_pads, 4)
        return q, v

    def pad_forces(self, stiffness: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``-K q - c v`` for ``stiffness`` of shape (n_pads, 3) = (K_n, K_t, K_m) per pad."""
        k = np.column_stack([stiffness[:, 0], stiffness[:, 1], stiffness[:, 1], stiffness[:, 2]])
        c = 2.0 * self.damping_ratio * np.sqrt(k * self.moved.reshape(self.n_pads, 4))
        return -k * q - c * v + self.weight_support.reshape(self.n_pads, 4)

    def apply(
        self,
        stiffness,
        lift_force: float,
        finger_forces=None,
        finger_targets=None,
        finger_max_force: float = 100.0,
    ):
        """Command the lift force (N, up), the fingers and the pad springs for the next step.

        Fingers are either force controlled (``finger_forces``, N inward) or held at
        ``finger_targets`` (joint positions, m) by PyBullet's implicit position motor, which
        stays stable at stiffnesses far above what an explicit force law allows at 1 kHz.
        Returns the pad state read for this step (positions, velocities).
        """
        stiffness = np.asarray(stiffness, dtype=float).reshape(self.n_pads, 3)
        q, v = self.pad_state()
        pads = self.pad_forces(stiffness, q, v).ravel().tolist()
        body = self.gripper.body
        if finger_targets is None:
            forces = [float(lift_force), *map(float, finger_forces), *pads]
            self.client.setJointMotorControlArray(
                body, self.joints, pybullet.TORQUE_CONTROL, forces=forces
            )
        else:
            self.client.setJointMotorControlArray(
                body,
                self.gripper.fingers,
                pybullet.POSITION_CONTROL,
                targetPositions=list(map(float, finger_targets)),
                forces=[finger_max_force] * self.n_pads,
            )
            self.client.setJointMotorControlArray(
                body,
                [self.gripper.lift, *self.pad_joints],
                pybullet.TORQUE_CONTROL,
                forces=[float(lift_force), *pads],
            )
        return q, v
