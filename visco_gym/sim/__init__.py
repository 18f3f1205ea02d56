"""PyBullet layer: a world that owns its client, grippers built in code, viscoelastic pads.

Only this package imports pybullet; the model (:mod:`visco_gym.model`) stays a pure layer beside it.
"""

from .gripper import FingerSpec, Gripper, build_gripper, tangent_pair
from .pads import PadController
from .simulator import Simulator

__all__ = ["FingerSpec", "Gripper", "PadController", "Simulator", "build_gripper", "tangent_pair"]
