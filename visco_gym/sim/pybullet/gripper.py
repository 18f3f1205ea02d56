"""PyBullet's gripper builder: a lifting palm, force-controlled fingers and compliant pads.

See :mod:`visco_gym.sim.gripper` for the layout; :class:`~visco_gym.sim.pybullet.pads.PadController`
drives the pads' joints with the creep model's stiffness.
"""

from __future__ import annotations

import numpy as np
import pybullet

from ..gripper import ARM_AXIS, FingerSpec, Gripper, quaternion_of, tangent_pair
from .simulator import Simulator

__all__ = ["FingerSpec", "Gripper", "build_gripper"]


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
