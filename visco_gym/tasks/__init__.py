"""Task definitions shared by every environment of a task: config schema, sampling, spaces,
timeline, survival and reward (docs/envs.md)."""

from .preload import PreloadTask
from .regrasp import RegraspTask

TASKS = {"preload": PreloadTask, "regrasp": RegraspTask}

__all__ = ["TASKS", "PreloadTask", "RegraspTask"]
