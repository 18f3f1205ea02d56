"""Grippers built in code: a lifting palm, force-controlled fingers and viscoelastic pads.

Every finger is a prismatic joint along its inward axis. Its pad hangs from it through four
joints in the pad's compliant directions, the normal (prismatic along the finger), two
tangential (prismatic, orthogonal) and the torsion (revolute about the normal), and the last
link carries the pad's collision box. :class:`~visco_gym.sim.pads.PadController` drives those
joints with the creep model's stiffness. The palm rides on a vertical prismatic joint (the lift).
All link frames keep the world orientation, so joint axes are world directions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pybullet

from .simulator import Simulator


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


def build_gripper(
    sim: Simulator,
    palm_position,
    fingers: list[FingerSpec],
    pad_half_extents=(0.003, 0.015, 0.015),
    pad_radius: float | None = None,
    pad_friction: float = 1.0,
    finger_mass: float = 0.05,
    pad_mass: float = 0.01,
    palm_mass: float = 0.2,
) -> Gripper:
    """Build a gripper in ``sim`` (registered as ``"gripper"``), every joint torque controlled.

    ``pad_radius`` (m) makes each pad the cap of a sphere of that radius (the fingertip's R_f):
    one contact point at the Hertz contact's centre. Without it the pad is a flat box, which
    touches at its corners. A sphere pad reaches far behind its cap: keep it from touching
    anything but the object (:meth:`Simulator.only_touch`).
    """
    c = sim.client
    masses, shapes, visuals, positions, parents, types, axes = [], [], [], [], [], [], []

    def link(mass, shape, position, parent, joint_type, axis, visual=-1) -> int:
        masses.append(mass)
        shapes.append(shape)
        visuals.append(visual)
        positions.append(list(position))
        parents.append(parent)
        types.append(joint_type)
        axes.append(list(axis))
        return len(masses)  # link numbers start at 1; joint index = link number - 1

    # What the camera sees: a pad is drawn as its contact patch (a sphere pad's collision shape
    # is a ball of radius R_f, far larger than the fingertip), a finger as a rod behind it.
    grey, pad_colour = [0.35, 0.35, 0.38, 1.0], [0.85, 0.45, 0.2, 1.0]
    palm_visual = c.createVisualShape(
        pybullet.GEOM_BOX, halfExtents=[0.008, 0.008, 0.008], rgbaColor=grey
    )
    lift = link(
        palm_mass, -1, (0, 0, 0), 0, pybullet.JOINT_PRISMATIC, (0, 0, 1), visual=palm_visual
    )
    finger_links, normal_links, tangent_links, torsion_links, tangents = [], [], [], [], []
    arm_links: list[int | None] = []
    half = list(pad_half_extents)
    for spec in fingers:
        n = np.asarray(spec.axis, dtype=float) / np.linalg.norm(spec.axis)
        t1, t2 = tangent_pair(n)
        # The pad box is thin along the finger axis: rotate the box's x onto it.
        rod = 0.03  # m drawn behind the pad
        along_axis = quaternion_of([n, t1, t2])  # box x onto the finger axis
        finger_visual = c.createVisualShape(
            pybullet.GEOM_BOX,
            halfExtents=[rod / 2, 0.003, 0.003],
            rgbaColor=grey,
            visualFramePosition=list(-n * (rod / 2 - half[0])),
            visualFrameOrientation=along_axis,
        )
        if spec.pivot is None:
            arm_links.append(None)
            finger = link(
                finger_mass, -1, spec.origin, lift, pybullet.JOINT_PRISMATIC, n, finger_visual
            )
        else:
            arm = link(finger_mass, -1, spec.pivot, lift, pybullet.JOINT_REVOLUTE, ARM_AXIS)
            arm_links.append(arm)
            offset = np.subtract(spec.origin, spec.pivot)
            finger = link(finger_mass, -1, offset, arm, pybullet.JOINT_PRISMATIC, n, finger_visual)
        normal = link(pad_mass, -1, (0, 0, 0), finger, pybullet.JOINT_PRISMATIC, n)
        tan_1 = link(pad_mass, -1, (0, 0, 0), normal, pybullet.JOINT_PRISMATIC, t1)
        tan_2 = link(pad_mass, -1, (0, 0, 0), tan_1, pybullet.JOINT_PRISMATIC, t2)
        pad_visual = c.createVisualShape(
            pybullet.GEOM_BOX,
            halfExtents=half,
            rgbaColor=pad_colour,
            visualFrameOrientation=along_axis,
        )
        if pad_radius is None:  # a flat pad: a box thin along the finger axis
            extents = np.abs(np.column_stack([n, t1, t2]) @ np.array(half))
            shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=list(extents))
        else:  # a curved fingertip: a sphere of radius R_f, its tip where the box face was
            centre = n * (half[0] - pad_radius)
            shape = c.createCollisionShape(
                pybullet.GEOM_SPHERE, radius=pad_radius, collisionFramePosition=list(centre)
            )
        torsion = link(pad_mass, shape, (0, 0, 0), tan_2, pybullet.JOINT_REVOLUTE, n, pad_visual)
        finger_links.append(finger)
        normal_links.append(normal)
        tangent_links.append((tan_1, tan_2))
        torsion_links.append(torsion)
        tangents.append((t1, t2))
    count = len(masses)
    body = c.createMultiBody(
        0.0,
        -1,
        -1,
        list(palm_position),
        [0, 0, 0, 1],
        linkMasses=masses,
        linkCollisionShapeIndices=shapes,
        linkVisualShapeIndices=visuals,
        linkPositions=positions,
        linkOrientations=[[0, 0, 0, 1]] * count,
        linkInertialFramePositions=[[0, 0, 0]] * count,
        linkInertialFrameOrientations=[[0, 0, 0, 1]] * count,
        linkParentIndices=parents,
        linkJointTypes=types,
        linkJointAxis=axes,
    )
    sim.add("gripper", body)
    for j in range(count):
        c.changeDynamics(
            body,
            j,
            lateralFriction=pad_friction,
            linearDamping=0.0,
            angularDamping=0.0,
            jointDamping=0.0,
        )
    # Free every joint of PyBullet's default velocity motors: all are torque controlled.
    c.setJointMotorControlArray(
        body, list(range(count)), pybullet.VELOCITY_CONTROL, forces=[0.0] * count
    )
    joint = lambda link_number: link_number - 1  # noqa: E731
    return Gripper(
        body=body,
        lift=joint(lift),
        fingers=[joint(x) for x in finger_links],
        pad_normal=[joint(x) for x in normal_links],
        pad_tangent=[(joint(a), joint(b)) for a, b in tangent_links],
        pad_torsion=[joint(x) for x in torsion_links],
        tangents=tangents,
        arms=[None if x is None else joint(x) for x in arm_links],
        pad_mass=float(pad_mass),
        finger_mass=float(finger_mass),
        pad_tip=float(half[0]),
    )
