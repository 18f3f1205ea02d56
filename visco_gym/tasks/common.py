"""Pieces shared by the task definitions: scaling, quasi-static survival, reward weighting.

All kernels take a backend ``xp`` (:data:`~visco_gym.model._backend.NUMPY` or ``SCALAR``) so the
same code serves the single environments (Python floats), the native vector environments and
the analytic optimum (numpy arrays).
"""

from __future__ import annotations

import math

from ..model._backend import NUMPY
from ..model.grasp import _is_zero, planar_solve

GRAVITY = 9.81  # m/s^2
TORSION_FRICTION_FACTOR = 3.0 * math.pi / 16.0  # max friction torque / (mu F_n a), Hertz pressure


# --- scaling between physical values and the normalized spaces ---------------------------------


def to_unit(value, bounds: tuple[float, float], log: bool = False, xp=NUMPY):
    """Map ``value`` in ``bounds`` to [-1, 1] (log-scaled when ``log``); 0 for a fixed value."""
    low, high = bounds
    if high == low:
        return 0.0 * value
    if log:
        return 2.0 * (xp.log(value) - math.log(low)) / (math.log(high) - math.log(low)) - 1.0
    return 2.0 * (value - low) / (high - low) - 1.0


def from_unit(u, bounds: tuple[float, float]):
    """Map ``u`` in [-1, 1] linearly onto ``bounds``."""
    low, high = bounds
    return low + 0.5 * (u + 1.0) * (high - low)


def draw(u, bounds: tuple[float, float], log: bool = False):
    """A uniform (or log-uniform) draw in ``bounds`` from a uniform ``u`` in [0, 1)."""
    low, high = bounds
    if log and high > low:
        return low * (high / low) ** u
    return low + u * (high - low)


# --- quasi-static survival of a perturbation ---------------------------------------------------


def _deformation(x, z, nx, nz, displacement):
    """Normal, tangential and rotational deformation of a contact for an object displacement."""
    dx, dz, dtheta = displacement
    ux = dx + dtheta * z
    uz = dz - dtheta * x
    if _is_zero(nz):  # normal along +-x
        return nx * ux, nx * uz, dtheta
    return nx * ux + nz * uz, nx * uz - nz * ux, dtheta


def survival_interval(
    entries,
    contacts,
    gravity_wrench,
    direction,
    tol_translation,
    tol_rotation,
    xp=NUMPY,
):
    """Perturbation magnitudes the grasp survives, quasi-statically: ``(low, high, d_g, d_1)``.

    The object carries its weight (``gravity_wrench``, N and N m, in the planar frame) and a
    perturbation ``P * direction`` (``direction`` a unit wrench). The linear grasp stiffness
    (``entries`` of K) gives the displacement ``K^-1 w`` and each contact's deformation, hence its
    forces: normal ``N = F_n - K_n e_n``, tangential ``-K_t e_t`` and torsional ``-K_m e_m``. The
    grasp survives ``P`` when, at every contact, ``N >= 0`` (no separation), ``|K_t e_t| <= mu N``
    (no slip), ``|K_m e_m| <= (3 pi / 16) mu a N`` (no twist slip, Hertz pressure), and the
    perturbation displacement ``P K^-1 direction`` stays within the translation (m) and rotation
    (rad) tolerances. Every condition is affine in ``P``, so the survived set is an interval
    ``[low, high]`` (empty when ``low > high``).

    ``contacts`` iterates over ``(x, z, n_x, n_z, K_n, K_t, K_m, F_n, mu, a)``. Returns also the
    displacement under gravity ``d_g`` and per unit perturbation ``d_1`` (3-tuples).
    """
    d_g, d_1 = planar_solve(entries, gravity_wrench, direction, xp=xp)
    constraints = [(tol_translation, -xp.hypot(d_1[0], d_1[1])), (tol_rotation, -xp.abs(d_1[2]))]
    for x, z, nx, nz, k_n, k_t, k_m, f_n, mu, a in contacts:
        en_g, et_g, em_g = _deformation(x, z, nx, nz, d_g)
        en_1, et_1, em_1 = _deformation(x, z, nx, nz, d_1)
        normal_a, normal_b = f_n - k_n * en_g, -k_n * en_1
        mu_m = TORSION_FRICTION_FACTOR * mu * a
        per_contact = [(normal_a, normal_b)]
        for sign in (1.0, -1.0):
            per_contact.append(
                (mu * normal_a - sign * k_t * et_g, mu * normal_b - sign * k_t * et_1)
            )
            per_contact.append(
                (mu_m * normal_a - sign * k_m * em_g, mu_m * normal_b - sign * k_m * em_1)
            )
        constraints.extend(per_contact)
    low, high = xp.feasible_interval(constraints)
    return low, high, d_g, d_1


def holds_load(entries, contacts, wrench, xp=NUMPY):
    """1.0 where the grasp carries ``wrench`` (e.g. the weight) without separating or slipping.

    The conditions of :func:`survival_interval` at ``P = 0``, without the perturbation's
    solve: a cheaper test for whether the object is dropped.
    """
    displacement = planar_solve(entries, wrench, xp=xp)
    margin = None
    for x, z, nx, nz, k_n, k_t, k_m, f_n, mu, a in contacts:
        e_n, e_t, e_m = _deformation(x, z, nx, nz, displacement)
        normal = f_n - k_n * e_n
        slack = xp.minimum(
            xp.minimum(normal, mu * normal - xp.abs(k_t * e_t)),
            TORSION_FRICTION_FACTOR * mu * a * normal - xp.abs(k_m * e_m),
        )
        margin = slack if margin is None else xp.minimum(margin, slack)
    return 1.0 * (margin >= 0)


def survival_probability(low, high, p_max, spread=1.0, xp=NUMPY):
    """P(low <= P <= high) for a magnitude ``P`` uniform on [(1 - spread) p_max, p_max].

    A degenerate range (``p_max = 0`` or ``spread = 0``) is the point ``P = p_max``.
    """
    top = p_max
    bottom = (1.0 - spread) * p_max
    width = top - bottom
    if width == 0:
        return 1.0 * (low <= top) * (high >= top)
    covered = xp.minimum(high, top) - xp.maximum(low, bottom)
    return xp.maximum(covered, 0.0) / width


def metric_term(g, reference, weights):
    """Weighted sum of the metrics normalized by a reference grasp: ``sum_i w_i G_i / G_i_ref``."""
    return sum(w * gi / ri for gi, ri, w in zip(g, reference, weights, strict=True))
