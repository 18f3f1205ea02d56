"""Analytic optima of the tasks: global search for Preload, dynamic programming for Regrasp."""

from .preload import PreloadOptimum, optimal_preload
from .regrasp import OptimalRegraspPolicy, RegraspSolution, solve_regrasp

__all__ = [
    "OptimalRegraspPolicy",
    "PreloadOptimum",
    "RegraspSolution",
    "optimal_preload",
    "solve_regrasp",
]
