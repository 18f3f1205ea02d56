"""The PyBullet backend: the only code of visco-gym that imports ``pybullet``.

- :class:`Simulator` (:mod:`.simulator`): one world that owns its physics client, builds
  bodies, reads contacts and states, moves, pushes, steps and renders;
- :func:`build_gripper` (:mod:`.gripper`): grippers built in code, pads on compliant joints;
- :class:`PadController` (:mod:`.pads`): the pads' springs with the creep model's stiffness and
  the fingers', arms' and lift's motors, one PyBullet call per physics step.

It implements :class:`visco_gym.sim.backend.Backend`, the boundary the backend-neutral phase
logic (:mod:`visco_gym.sim.episode`) and the scenes are written against. PyBullet's own output
(its build banner on import, ``argv[0]=`` on every connection) is taken off the standard
output and sent to the ``visco_gym.sim.pybullet`` logger (:func:`quiet`): a library does not
print, and nothing PyBullet says is lost.
"""

from ._quiet import quiet

with quiet():
    import pybullet  # noqa: F401  (its build banner goes to the logger)

from .gripper import build_gripper
from .pads import PadController
from .simulator import Simulator, display_available

__all__ = ["PadController", "Simulator", "build_gripper", "display_available", "quiet"]
