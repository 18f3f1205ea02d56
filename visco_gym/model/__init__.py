"""The viscoelastic grasp model of Li & Ma (Evaluation of Viscoelastic Contact Effects on Grasping).

Pure numpy/scipy; no simulator. Layers, each a module:

- :mod:`~visco_gym.model.material`: generalized Maxwell materials, creep, g(t) (Eqs. 1-12)
- :mod:`~visco_gym.model.contact`: contact stiffness with load ages (Eqs. 13-20, 32-34)
- :mod:`~visco_gym.model.grasp`: grasp stiffness matrices and the metrics G1-G3 (Eqs. 21-29)
- :mod:`~visco_gym.model.cases`: the case studies of Section III

SI units throughout. ``creep="exact"`` (default) or ``"paper"`` selects the creep-modulus
definition everywhere (see ``docs/model.md``).
"""

from . import cases
from ._checks import CREEP_DEFINITIONS
from .contact import contact_stiffness, effective_radius, hertz_radius
from .grasp import (
    grasp_metrics,
    planar_contact_jacobian,
    planar_grasp_stiffness,
    spatial_grasp_stiffness,
    tangent_basis,
)
from .material import PRESETS, VHB4910, KelvinChain, Material, instantaneous_elastic

__all__ = [
    "CREEP_DEFINITIONS",
    "PRESETS",
    "VHB4910",
    "KelvinChain",
    "Material",
    "cases",
    "contact_stiffness",
    "effective_radius",
    "grasp_metrics",
    "hertz_radius",
    "instantaneous_elastic",
    "planar_contact_jacobian",
    "planar_grasp_stiffness",
    "spatial_grasp_stiffness",
    "tangent_basis",
]
