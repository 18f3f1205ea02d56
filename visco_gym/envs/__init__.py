"""Gymnasium environments of the visco-gym tasks (registered by ``import visco_gym``).

The generic classes live here; the per-task classes (``PreloadAnalyticEnv``,
``PreloadAnalyticVectorEnv``, ``PreloadEnv``, ``RegraspAnalyticEnv``, ...) are generated from
the tasks' records and published in this module by :func:`visco_gym.registration.register_task`.
"""

from .analytic import AnalyticEnv, AnalyticVectorEnv, TaskEnv, check_action
from .simulated import SimulatedEnv

__all__ = ["AnalyticEnv", "AnalyticVectorEnv", "SimulatedEnv", "TaskEnv", "check_action"]
