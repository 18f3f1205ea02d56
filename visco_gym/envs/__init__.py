"""Gymnasium environments of the visco-gym tasks (registered by ``import visco_gym``)."""

from .analytic import (
    AnalyticEnv,
    AnalyticVectorEnv,
    PreloadAnalyticEnv,
    PreloadAnalyticVectorEnv,
    RegraspAnalyticEnv,
    RegraspAnalyticVectorEnv,
)
from .pybullet_envs import PreloadEnv, RegraspEnv, SimulatedEnv

__all__ = [
    "AnalyticEnv",
    "AnalyticVectorEnv",
    "PreloadAnalyticEnv",
    "PreloadAnalyticVectorEnv",
    "PreloadEnv",
    "RegraspAnalyticEnv",
    "RegraspAnalyticVectorEnv",
    "RegraspEnv",
    "SimulatedEnv",
]
