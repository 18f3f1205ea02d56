"""Contact stiffness of a viscoelastic fingertip with load ages (paper Eqs. 13-20, 32-34).

A contact carries three load ages (MODEL.md §3), all in seconds:

- ``t_n``: time since the normal force ``F_n`` was applied. Creep under it enlarges the contact
  (Eq. 14: ``a = a_0 / sqrt(g(t_n))``) and softens the normal modulus.
- ``t_t``: time since the tangential load was applied (0: none yet).
- ``t_m``: time since the torsional load was applied (0: none yet).

With ``S(t) = E(t) / (2 (1 + nu))`` one formula covers Eqs. 16-20 and 32-34::

    K_n = 2 a E(t_n) / (1 - nu^2)      (N/m)
    K_t = 4 a S(t_t) / (2 - nu)        (N/m)
    K_m = 16/3 a^3 S(t_m)              (N m/rad)

Eqs. 16-18 are ``t_n = t_t = t_m = t``; Eqs. 19-20 (normal force only) are ``t_t = t_m = 0``;
Eqs. 32-34 (normal contact settled before the lift) are ``t_n`` long. The paper's Eq. 20 prints
``[1/g]^3`` and drops ``E_0``; the formula above gives the correct ``E_0 g^(-3/2)``.
"""

from __future__ import annotations

import numpy as np

from . import _checks
from .backend import NUMPY
from .material import Material


def effective_radius(r_f=0.1, r_b=np.inf) -> np.ndarray:
    """Effective radius of curvature ``R`` with ``1/R = 1/R_f + 1/R_b`` (Hertz), m.

    ``r_f`` is the fingertip's radius (> 0). ``r_b`` is the object's: > 0 convex, < 0 concave,
    ``inf`` (default) flat. A concave surface tighter than the fingertip (``R <= 0``) cannot be
    touched at one point and is an error.
    """
    r_f = _checks.positive("r_f", r_f)
    r_b = _checks.as_array("r_b", r_b, allow_inf=True)
    if (r_b == 0).any():
        raise ValueError("r_b must be non-zero (use inf for a flat object), got 0.0")
    curvature = 1.0 / r_f + 1.0 / r_b
    bad = curvature <= 0
    if bad.any():
        rf, rb = np.broadcast_arrays(r_f, r_b)
        i = tuple(np.argwhere(np.broadcast_to(bad, rf.shape))[0]) if rf.ndim else ()
        raise ValueError(
            "effective radius must be > 0: a concave object (r_b < 0) must be flatter than the "
            f"fingertip (|r_b| > r_f), got r_f={float(rf[i])!r}, r_b={float(rb[i])!r}"
        )
    return 1.0 / curvature


def hertz_radius(material: Material, f_n, r_f=0.1, r_b=np.inf, creep: str = "exact") -> np.ndarray:
    """Instantaneous Hertz contact radius (Eq. 15), m.

    ``a_0 = (3 (1 - nu^2) F_n R / (4 E_0))^(1/3)``.

    ``f_n`` is the normal force (N, > 0); ``E_0 = E(0)`` of the creep definition.
    """
    f_n = _checks.positive("f_n", f_n)
    radius = effective_radius(r_f, r_b)
    e0 = material.initial_modulus(creep)
    return np.cbrt(3.0 * (1.0 - material.nu**2) * f_n * radius / (4.0 * e0))


def _ages(t_n, t_t, t_m) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t_n = _checks.non_negative("t_n", t_n)
    t_t = _checks.non_negative("t_t", t_t)
    t_m = _checks.non_negative("t_m", t_m)
    for name, age in (("t_t", t_t), ("t_m", t_m)):
        later = age > t_n
        if later.any():
            a, n = np.broadcast_arrays(age, t_n)
            i = tuple(np.argwhere(np.broadcast_to(later, a.shape))[0])
            raise ValueError(
                f"{name} must not exceed t_n (a load on a contact cannot predate the contact), "
                f"got {name}={float(a[i])!r} > t_n={float(n[i])!r}"
            )
    return t_n, t_t, t_m


def contact_stiffness(
    material: Material,
    f_n,
    t_n,
    t_t,
    t_m,
    r_f=0.1,
    r_b=np.inf,
    creep: str = "exact",
    gamma=1.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the normal, tangential, torsional stiffness ``(K_n, K_t, K_m)`` (Eqs. 13-20).

    Parameters
    ----------
    material : Material
        The fingertip material.
    f_n : array_like
        Normal force, N (> 0).
    t_n, t_t, t_m : array_like
        Load ages, s (>= 0, ``t_t, t_m <= t_n``): see the module docstring.
    r_f, r_b : array_like
        Fingertip and object radii of curvature, m (see :func:`effective_radius`).
    creep : {"exact", "paper"}
        Creep-modulus definition (MODEL.md §2).
    gamma : array_like
        Viscosity coefficient (Eq. 11) applied on top of ``material``; broadcasts, so a batch of
        contacts may each have its own. ``gamma`` scales all times: ``g_gamma(t) = g(t / gamma)``.

    Returns
    -------
    K_n, K_t : ndarray
        N/m.
    K_m : ndarray
        N m/rad.

    All array arguments broadcast together.
    """
    creep = _checks.creep_definition(creep)
    t_n, t_t, t_m = _ages(t_n, t_t, t_m)
    gamma = _checks.positive("gamma", gamma)
    f_n = _checks.positive("f_n", f_n)

    # Ages often coincide (Eqs. 16-18: all equal; Eqs. 19-20: two are zero): evaluate g once each.
    cache: dict[int, np.ndarray] = {}

    def g_of(age: np.ndarray) -> np.ndarray:
        key = id(age)
        if key not in cache:
            cache[key] = material.g_kernel(age / gamma, creep)
        return cache[key]

    if t_t is not t_n and np.array_equal(t_t, t_n):
        t_t = t_n
    if t_m is not t_n and np.array_equal(t_m, t_n):
        t_m = t_n
    elif t_m is not t_t and np.array_equal(t_m, t_t):
        t_m = t_t
    g_n, g_t, g_m = g_of(t_n), g_of(t_t), g_of(t_m)
    radius = effective_radius(r_f, r_b)
    k_n, k_t, k_m = stiffness_from_g(material, creep, f_n, radius, g_n, g_t, g_m)
    shape = np.broadcast_shapes(np.shape(k_n), np.shape(k_t), np.shape(k_m))
    return tuple(
        np.asarray(k) if np.shape(k) == shape else np.broadcast_to(k, shape).copy()
        for k in (k_n, k_t, k_m)
    )


def stiffness_from_g(material: Material, creep: str, f_n, radius, g_n, g_t, g_m, xp=NUMPY):
    """Kernel of :func:`contact_stiffness` given the effect-function values at the three ages.

    No validation: callers pass checked forces, radii and ``g = g(age / gamma)`` values. Works on
    numpy arrays or Python floats (``xp``).
    """
    a = contact_radius_from_g(material, creep, f_n, radius, g_n, xp)
    return stiffness_from_contact_radius(material, creep, a, g_n, g_t, g_m)


def stiffness_from_contact_radius(material: Material, creep: str, a, g_n, g_t, g_m):
    """``(K_n, K_t, K_m)`` (Eq. 13 with E(t) = E_0 g(t)) for a contact radius ``a`` (m)."""
    nu = material.nu
    e0 = material.initial_modulus(creep)
    shear0 = e0 / (2.0 * (1.0 + nu))
    k_n = 2.0 * a * (e0 * g_n) / (1.0 - nu**2)
    k_t = 4.0 * a * (shear0 * g_t) / (2.0 - nu)
    # a * a * a, not a**3: numpy's power has no fast path for the cube (x10 the time)
    k_m = (16.0 / 3.0) * (a * a * a) * (shear0 * g_m)
    return k_n, k_t, k_m


def contact_radius_from_g(material: Material, creep: str, f_n, radius, g_n, xp=NUMPY):
    """Contact radius ``a = a_0 / sqrt(g(t_n))`` (Eqs. 14-15), m; kernel without validation."""
    e0 = material.initial_modulus(creep)
    a0 = xp.cbrt(3.0 * (1.0 - material.nu**2) * f_n * radius / (4.0 * e0))
    return a0 / xp.sqrt(g_n)
