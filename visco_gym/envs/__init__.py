"""Gymnasium environments of the visco-gym tasks (registered by ``import visco_gym``)."""

from .analytic import (
    AnalyticEnv,
    AnalyticVectorEnv,
    PreloadAnalyticEnv,
    PreloadAnalyticVectorEnv,
    RegraspAnalyticEnv,
    RegraspAnalyticVectorEnv,
)

__all__ = [
    "AnalyticEnv",
    "AnalyticVectorEnv",
    "PreloadAnalyticEnv",
    "PreloadAnalyticVectorEnv",
    "RegraspAnalyticEnv",
    "RegraspAnalyticVectorEnv",
]
