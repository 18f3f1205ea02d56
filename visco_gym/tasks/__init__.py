"""Task definitions shared by every environment of a task: config schema, sampling, spaces,
timeline, survival and reward (docs/envs.md)."""

from .preload import PreloadTask

TASKS = {"preload": PreloadTask}

__all__ = ["TASKS", "PreloadTask"]
