"""The PyBullet world (moved to :mod:`visco_gym.sim.pybullet.simulator`; this name stays)."""

from ..constants import GRAVITY
from .backend import display_available
from .pybullet.simulator import Simulator

__all__ = ["GRAVITY", "Simulator", "display_available"]
