"""Grippers as the simulation sees them: finger layouts and the joint indices of a built one.

Backend-neutral records: a backend's builder (PyBullet's:
:func:`visco_gym.sim.pybullet.gripper.build_gripper`) makes the bodies and returns a
:class:`Gripper`. Every finger is a prismatic joint along its inward axis; its pad hangs from it
through four joints in the pad's compliant directions, the normal (prismatic along the finger),
two tangential (prismatic, orthogonal) and the torsion (revolute about the normal), and the last
link carries the pad's collision shape. The palm rides on a vertical prismatic joint (the lift).
All link frames keep the world orientation, so joint axes are world directions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class FingerSpec:
    """Where a finger starts (relative to the palm, m) and the unit axis it closes along.

    ``pivot`` (relative to the palm, m) mounts the finger on an arm that turns about the
    world's ``-y`` axis through that point: a positive arm angle turns the finger
    counter-clockwise in the x-z plane (from +x towards +z), moving its contact around an
    object centred on the pivot.
    """

    origin: tuple[float, float, float]
    axis: tuple[float, float, float]
    pivot: tuple[float, float, float] | None = None


ARM_AXIS = (0.0, -1.0, 0.0)


def rotate_xz(vector, angle: float) -> np.ndarray:
    """``vector`` turned by ``angle`` (rad) counter-clockwise in the x-z plane (about -y)."""
    x, y, z = vector
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * x - s * z, y, s * x + c * z])


@dataclass
class Gripper:
    """Joint indices of a built gripper (one entry per finger, in the order of the specs)."""

    body: int
    lift: int
    fingers: list[int]
    pad_normal: list[int]
    pad_tangent: list[tuple[int, int]]
    pad_torsion: list[int]
    tangents: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    arms: list[int | None] = field(default_factory=list)  # arm joint of each finger, if any
    pad_mass: float = 0.0  # mass of each link of a pad chain, kg
    finger_mass: float = 0.0  # mass of each finger link, kg
    pad_tip: float = 0.0  # m from a pad link's origin to its tip, along the closing axis

    @property
    def pad_links(self) -> list[int]:
        """The links that carry the pads' collision shapes (those of the torsion joints)."""
        return self.pad_torsion

    @property
    def pad_joints(self) -> list[int]:
        """All pad joints, pad by pad: normal, tangent 1, tangent 2, torsion."""
        out = []
        for n, (t1, t2), m in zip(self.pad_normal, self.pad_tangent, self.pad_torsion, strict=True):
            out += [n, t1, t2, m]
        return out

    @property
    def joints(self) -> list[int]:
        """Every joint: the lift, the fingers, then the pads'."""
        return [self.lift, *self.fingers, *self.pad_joints]

    def pad_axes(self, arm_angles=None) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """World ``(normal, t1, t2)`` of each pad, its arm at ``arm_angles`` (rad, default 0)."""
        out = []
        for i, (t1, t2) in enumerate(self.tangents):
            angle = 0.0 if arm_angles is None or self.arms[i] is None else arm_angles[i]
            axes = (np.cross(t1, t2), t1, t2)
            out.append(tuple(rotate_xz(a, angle) for a in axes))
        return out


def quaternion_of(axes) -> list[float]:
    """Quaternion (x, y, z, w) of the rotation whose matrix has columns ``axes`` (orthonormal)."""
    m = np.column_stack(axes)
    w = np.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    x = np.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2
    y = np.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2
    z = np.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2
    x = np.copysign(x, m[2, 1] - m[1, 2])
    y = np.copysign(y, m[0, 2] - m[2, 0])
    z = np.copysign(z, m[1, 0] - m[0, 1])
    return [float(x), float(y), float(z), float(w)]


def tangent_pair(axis) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing ``axis`` to an orthonormal basis."""
    n = np.asarray(axis, dtype=float)
    n = n / np.linalg.norm(n)
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(helper, n)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)
