"""Analytic optima of the tasks: global search for Preload, dynamic programming for Regrasp."""

from .preload import PreloadOptimum, optimal_preload

__all__ = ["PreloadOptimum", "optimal_preload"]
