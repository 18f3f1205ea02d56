"""Fingertip materials from measured relaxation and creep tests.

:mod:`~visco_gym.materials.fit` fits Prony series (generalized Maxwell / Kelvin) to a test's
measured histories; :mod:`~visco_gym.materials.reader` reads test-machine files. See
``docs/materials.md``.
"""

from .fit import (
    PronyFit,
    creep_compliance,
    fit_creep,
    fit_relaxation,
    hereditary,
    relaxation_from_creep,
    relaxation_modulus,
    shear_creep_compliance,
    stretch_measure,
)

__all__ = [
    "PronyFit",
    "creep_compliance",
    "fit_creep",
    "fit_relaxation",
    "hereditary",
    "relaxation_from_creep",
    "relaxation_modulus",
    "shear_creep_compliance",
    "stretch_measure",
]
