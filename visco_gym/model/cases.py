"""The case studies of the paper's Section III: one, two and three viscoelastic fingertips.

Every function broadcasts over its array arguments (offsets, angles, times, forces, preloads,
viscosity coefficients), so a whole figure or a batch of environments is one call.

Loading (MODEL.md §4):

- ``"loaded"``: tangential and torsional loads act from t = 0 (the object is lifted at once),
  so all three ages equal ``t`` (Eqs. 16-18). With ``preload > 0`` the normal force was held
  for ``preload`` seconds before the lift: ``t_n = preload + t``.
- ``"normal"``: normal force only (Eqs. 19-20): ``t_n = preload + t``, ``t_t = t_m = 0``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import _checks
from .contact import contact_stiffness
from .grasp import grasp_metrics, planar_grasp_stiffness
from .material import VHB4910, Material, as_materials

LOADINGS = ("loaded", "normal")


def loading_ages(
    t, loading: str = "loaded", preload=0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Load ages ``(t_n, t_t, t_m)`` (s) at time ``t`` after the lift for a loading name."""
    loading = _checks.choice("loading", loading, LOADINGS)
    t = _checks.non_negative("t", t)
    preload = _checks.non_negative("preload", preload)
    t_n = t + preload if np.any(preload) else t
    if loading == "loaded":
        return t_n, t, t
    zero = np.zeros(np.shape(t_n))
    return t_n, zero, zero


def single_finger(
    t,
    f_n=5.0,
    loading: str = "loaded",
    material: Material = VHB4910,
    r_f=0.1,
    r_b=np.inf,
    creep: str = "exact",
    preload=0.0,
    gamma=1.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Case 1 (Fig. 3(a)): ``(K_n, K_t, K_m)`` of one fingertip over time (Figs. 4-5)."""
    t_n, t_t, t_m = loading_ages(t, loading, preload)
    return contact_stiffness(material, f_n, t_n, t_t, t_m, r_f, r_b, creep, gamma)


def _finger_stiffness(materials, f_n, ages, r_f, r_b, creep, gamma):
    """Stack ``(K_n, K_t, K_m)`` over fingers on a last axis; each distinct material once."""
    results: dict[Material, tuple[np.ndarray, ...]] = {}
    per_finger = []
    for material in materials:
        if material not in results:
            results[material] = contact_stiffness(material, f_n, *ages, r_f, r_b, creep, gamma)
        per_finger.append(results[material])
    return [np.stack(ks, axis=-1) for ks in zip(*per_finger, strict=True)]


def _metrics_of_contacts(positions, normals, materials, f_n, ages, r_f, r_b, creep, gamma):
    k_n, k_t, k_m = _finger_stiffness(materials, f_n, ages, r_f, r_b, creep, gamma)
    shape = np.broadcast_shapes(positions.shape[:-1], k_n.shape)
    positions = np.broadcast_to(positions, (*shape, 2))
    normals = np.broadcast_to(normals, (*shape, 2))
    return grasp_metrics(planar_grasp_stiffness(positions, normals, k_n, k_t, k_m))


def two_finger_contacts(offset, half_width=0.03) -> tuple[np.ndarray, np.ndarray]:
    """Contacts ``(+-w, X)`` with inward normals ``-+x`` of a parallel grasp (Fig. 3(b)).

    Returns positions and normals of shape ``(..., 2, 2)`` as ``(x, z)``.
    """
    offset = _checks.as_array("offset", offset)
    w = _checks.positive("half_width", half_width)
    w, x = np.broadcast_arrays(w, offset)
    positions = np.stack([np.stack([w, x], -1), np.stack([-w, x], -1)], axis=-2)
    normals = np.broadcast_to(np.array([[-1.0, 0.0], [1.0, 0.0]]), positions.shape)
    return positions, normals


def two_finger(
    offset,
    t,
    f_n=5.0,
    loading: str = "loaded",
    half_width=0.03,
    materials: Sequence[Material] | None = None,
    creep: str = "exact",
    r_f=0.1,
    preload=0.0,
    gamma=1.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Case 2 (Fig. 3(b)): ``(G1, G2, G3)`` of a two-finger parallel grasp of a flat object.

    Parameters
    ----------
    offset : array_like
        Offset ``X`` of both contacts from the centre of mass along z, m.
    t : array_like
        Time since the lift (``loaded``) or since closing (``normal``), s.
    f_n : array_like
        Grasp (normal) force of each finger, N.
    loading : {"loaded", "normal"}
        See the module docstring.
    half_width : array_like
        Half the object's width ``w``, m (contacts at x = +-w).
    materials : sequence of 2 Material, optional
        Fingertip materials (default both VHB 4910).
    creep : {"exact", "paper"}
        Creep-modulus definition.
    r_f : float
        Fingertip radius of curvature, m. The object is flat.
    preload : array_like
        Time the normal force was held before ``t`` starts, s.
    gamma : array_like
        Viscosity coefficient applied to every fingertip (Eq. 11).
    """
    materials = as_materials(materials, 2)
    ages = loading_ages(t, loading, preload)
    positions, normals = two_finger_contacts(offset, half_width)
    return _metrics_of_contacts(positions, normals, materials, f_n, ages, r_f, np.inf, creep, gamma)


def three_finger_contacts(theta, radius=0.04) -> tuple[np.ndarray, np.ndarray]:
    """Contacts of a three-finger grasp of a sphere (Fig. 3(c), Eqs. 29-30).

    Contact directions ``phi = pi/2, 3 pi/2 - theta, 3 pi/2 + theta`` in the x-z plane; contact at
    ``r (sin phi, cos phi)`` with the normal pointing to the centre. Shapes ``(..., 3, 2)``.
    """
    theta = _checks.as_array("theta", theta)
    outside = (theta <= 0) | (theta >= np.pi)
    if outside.any():
        raise ValueError(
            "theta must lie in (0, pi): at 0 fingertips 2 and 3 coincide, at pi they meet "
            f"fingertip 1; got {_checks._first_bad(theta, outside)}"
        )
    r = _checks.positive("radius", radius)
    # (sin phi, cos phi) at phi = pi/2, 3pi/2 -+ theta, written exactly.
    cos, sin = np.cos(theta), np.sin(theta)
    one, zero = np.ones_like(theta), np.zeros_like(theta)
    direction = np.stack(
        [np.stack([one, zero], -1), np.stack([-cos, -sin], -1), np.stack([-cos, sin], -1)], axis=-2
    )
    return np.asarray(r)[..., None, None] * direction, -direction


def three_finger(
    theta,
    t,
    f_n=5.0,
    loading: str = "loaded",
    radius=0.04,
    materials: Sequence[Material] | None = None,
    creep: str = "exact",
    r_f=0.1,
    preload=0.0,
    gamma=1.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Case 3 (Fig. 3(c)): ``(G1, G2, G3)`` of a three-finger grasp of a sphere.

    ``theta`` (rad, in (0, pi)) places fingertips 2 and 3 symmetrically about the pole opposite
    fingertip 1 (the paper's range is (0, pi/2]; a linear stiffness cannot tell a contact from
    its antipode, so theta and pi - theta give the same metrics);
    ``radius`` (m) is the sphere's, which is also the contacts' object curvature ``R_b``. Other
    parameters as :func:`two_finger`; ``materials`` lists three materials (fingertip 1 first).
    """
    materials = as_materials(materials, 3)
    ages = loading_ages(t, loading, preload)
    radius = _checks.positive("radius", radius)
    positions, normals = three_finger_contacts(theta, radius)
    # Every contact of the sphere has the same curvature, so R_b broadcasts like the batch.
    return _metrics_of_contacts(positions, normals, materials, f_n, ages, r_f, radius, creep, gamma)
