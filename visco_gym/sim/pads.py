"""The pads' controller (moved to :mod:`visco_gym.sim.pybullet.pads`; this name stays)."""

from .pybullet.pads import PadController

__all__ = ["PadController"]
