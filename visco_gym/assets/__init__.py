"""Gripper models of the PyBullet environments, built in code.

Each function builds its gripper in a world (:class:`~visco_gym.sim.backend.Backend`) with
the backend's ``build_gripper``: a palm on a vertical lift (joint 0), one
prismatic finger per fingertip and, per fingertip, a pad on four compliant joints (normal, two
tangential, torsion) whose collision shape is a sphere cap of the fingertip radius ``R_f``.
The pads touch the object only. Dimensions in metres; the palm's frame is the world's.

- :func:`parallel_gripper` (``Preload-v0``): two fingers closing along x on an object's flat
  sides at ``x = +-half_width``.
- :func:`three_finger_gripper` (``Regrasp-v0``): fingertip 1 closing from +x at the sphere's
  equator; fingertips 2-3 on arms turning about the sphere's centre (the palm), at
  ``(-r cos theta, -+r sin theta)`` in the x-z plane.
"""

from __future__ import annotations

import math

import numpy as np

from ..sim.backend import Backend
from ..sim.gripper import FingerSpec, Gripper

APPROACH_GAP = 0.005  # m between a pad's tip and the object before closing
PAD_FRICTION = 1.0  # Bullet multiplies it with the object's: the object's is the pair's


def _finish(sim: Backend, gripper: Gripper, target: str) -> Gripper:
    sim.only_touch(gripper.body, gripper.pad_links, target)  # the sphere caps reach far back
    return gripper


def parallel_gripper(
    sim: Backend, palm, half_width: float, fingertip_radius: float, target: str = "object"
) -> Gripper:
    """Two fingers facing each other along x, palm at ``palm``, pads ``half_width`` off it."""
    reach = half_width + APPROACH_GAP
    fingers = [FingerSpec((reach, 0, 0), (-1, 0, 0)), FingerSpec((-reach, 0, 0), (1, 0, 0))]
    gripper = sim.build_gripper(
        palm, fingers, pad_radius=fingertip_radius, pad_friction=PAD_FRICTION
    )
    return _finish(sim, gripper, target)


def three_finger_gripper(
    sim: Backend,
    centre,
    radius: float,
    theta: float,
    fingertip_radius: float,
    target: str = "object",
) -> Gripper:
    """Three fingertips on a sphere of ``radius`` at ``centre``, 2-3 at angle ``theta`` (rad)."""
    reach = radius + APPROACH_GAP
    lower = np.array([-math.cos(theta), 0.0, -math.sin(theta)])
    upper = np.array([-math.cos(theta), 0.0, math.sin(theta)])
    pivot = (0.0, 0.0, 0.0)
    fingers = [
        FingerSpec((reach, 0.0, 0.0), (-1.0, 0.0, 0.0)),
        FingerSpec(tuple(reach * lower), tuple(-lower), pivot=pivot),
        FingerSpec(tuple(reach * upper), tuple(-upper), pivot=pivot),
    ]
    gripper = sim.build_gripper(
        centre, fingers, pad_radius=fingertip_radius, pad_friction=PAD_FRICTION
    )
    return _finish(sim, gripper, target)
