"""The simulation layer: backend-neutral phase logic and scenes, and the PyBullet backend.

- :mod:`visco_gym.sim.backend`: the boundary (:class:`~visco_gym.sim.backend.Backend`), written
  so that another physics engine can be added beside PyBullet without touching the phase logic;
- :mod:`visco_gym.sim.episode`: one grasp episode's phases, clocks, fast-forward and
  measurements; :mod:`visco_gym.sim.scene`: the scene base the tasks' scenes derive from;
- :mod:`visco_gym.sim.pybullet`: the only code that imports ``pybullet``.

The model (:mod:`visco_gym.model`) stays a pure layer beside it.
"""

from .gripper import FingerSpec, Gripper, tangent_pair
from .pybullet import PadController, Simulator, build_gripper

__all__ = ["FingerSpec", "Gripper", "PadController", "Simulator", "build_gripper", "tangent_pair"]
