"""Deprecated alias of :mod:`visco_gym.model.backend` (kept for code written before 0.2)."""

from .backend import NUMPY, SCALAR  # noqa: F401
