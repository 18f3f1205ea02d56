"""Task definitions shared by every environment of a task, behind the interface of :mod:`.base`.

Config schema, sampling, spaces, decisions, measurement and score (docs/envs.md).

``BUILTIN`` holds the records of the tasks that ship with visco-gym; ``import visco_gym``
registers them. ``TASKS`` maps their names to their task classes (the table before 0.2).
"""

from . import preload, regrasp, tactile_preload, tactile_regrasp
from .base import StiffnessLaw, Task, TaskSpec
from .preload import PreloadTask
from .regrasp import RegraspTask
from .tactile_preload import TactilePreloadTask
from .tactile_regrasp import TactileRegraspTask

BUILTIN = (preload.SPEC, regrasp.SPEC, tactile_preload.SPEC, tactile_regrasp.SPEC)
TASKS = {spec.name: spec.task for spec in BUILTIN}

__all__ = [
    "BUILTIN",
    "TASKS",
    "PreloadTask",
    "RegraspTask",
    "StiffnessLaw",
    "TactilePreloadTask",
    "TactileRegraspTask",
    "Task",
    "TaskSpec",
]
