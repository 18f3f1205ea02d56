"""Pieces shared by the task definitions: scaling, quasi-static survival, reward weighting.

All kernels take a backend ``xp`` (:data:`~visco_gym.model.backend.NUMPY` or ``SCALAR``) so the
same code serves the single environments (Python floats), the native vector environments and
the analytic optimum (numpy arrays).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..constants import GRAVITY
from ..model.backend import NUMPY, SCALAR
from ..model.grasp import is_zero, planar_solve
from .config import Param

TORSION_FRICTION_FACTOR = 3.0 * math.pi / 16.0  # max friction torque / (mu F_n a), Hertz pressure


# --- schema pieces both tasks share ------------------------------------------------------------

CREEP = Param("str", "exact", "creep-modulus definition", choices=("exact", "paper"))
FINGERTIP_RADIUS = Param("float", 0.1, "radius of curvature of the pads, R_f", "m", 1e-3, 10.0)
FRICTION = Param("range", [0.5, 1.0], "pad-object friction coefficient", "", 0.01, 5.0)


def two_finger_object_schema() -> dict:
    """Return the schema of an object with flat-ish sides between two pads (both Preloads)."""
    return {
        "half_width": Param(
            "range", [0.02, 0.04], "half the object's width between the pads", "m", 1e-3, 1.0
        ),
        "mass": Param("range", [0.1, 0.5], "object mass", "kg", 1e-3, 100.0),
        "friction": FRICTION,
        "curvature": Param(
            "range",
            [0.0, 10.0],
            "side curvature 1/R_b (> 0 convex, 0 flat, < 0 concave)",
            "1/m",
            -9.0,
            1e3,
        ),
        "crush_force": Param(
            "range", [6.0, 15.0], "grasp force beyond which the object is damaged", "N", 0.01, 1e4
        ),
    }


def check_side_curvature(config: dict) -> None:
    """Refuse a concave side tighter than the pads (``1/R_f + curvature <= 0``), naming the key."""
    curvature = config["object"]["curvature"]
    if 1.0 / config["fingertip_radius"] + curvature[0] <= 0:
        raise ValueError(
            "config key 'object.curvature': a concave side must be flatter than the pads, "
            f"1/R_f + curvature > 0; got curvature {curvature[0]!r} with "
            f"R_f {config['fingertip_radius']!r}"
        )


def two_finger_contacts(half_width, offset, k_n, k_t, k_m, force, mu, a) -> tuple:
    """Return the contacts ``(x, z, n_x, n_z, K_n, K_t, K_m, F_n, mu, a)`` of two equal pads.

    The pads press on the sides ``x = +-half_width`` at height ``offset``, normals inward.
    """
    return (
        (half_width, offset, -1.0, 0.0, k_n, k_t, k_m, force, mu, a),
        (-half_width, offset, 1.0, 0.0, k_n, k_t, k_m, force, mu, a),
    )


def mirror_pads_entries(half_width, offset, k_n, k_t, k_m) -> tuple:
    """Return the planar entries of :func:`two_finger_contacts`' grasp stiffness, written out.

    ``K = 2 [[K_n, 0, K_n X], [0, K_t, 0], [K_n X, 0, K_n X^2 + K_t w^2 + K_m]]`` (Eqs. 21,
    26; ``w`` the half width, ``X`` the offset): :func:`~visco_gym.model.grasp.planar_entries`
    of the two contacts to the last bit (each pad's terms are equal or opposite: their sums
    are exact doublings or zeros, the moment entry summed in the same order), with the zeros
    as plain floats so that the solves and the metrics skip them.
    """
    k_n_x = k_n * offset
    normal, tangential = k_n_x * offset, k_t * half_width * half_width
    one_pad = normal + tangential + k_m
    # the second pad's terms added one by one, as planar_entries sums them
    return (2.0 * k_n, 0.0, 2.0 * k_n_x, 2.0 * k_t, 0.0, one_pad + normal + tangential + k_m)


def fingertip_columns(first, rest, forces) -> tuple:
    """Join fingertip 1's stiffnesses and the others' along the last axis (the fingertip).

    ``first``, ``rest``: ``(K_n, K_t, K_m)`` of fingertip 1 and of fingertips 2.., each
    broadcastable to ``forces[..., :1]`` and ``forces[..., 1:]``.
    """
    one, others = forces[..., :1].shape, forces[..., 1:].shape
    return tuple(
        np.concatenate([np.broadcast_to(a, one), np.broadcast_to(b, others)], axis=-1)
        for a, b in zip(first, rest, strict=True)
    )


def material_param(doc: str) -> Param:
    """Return the schema entry of a fingertip material."""
    return Param("material", {"preset": "VHB 4910"}, doc)


def gamma_param(doc: str) -> Param:
    """Return the schema entry of a viscosity coefficient drawn per episode (log-uniform)."""
    return Param("range", [0.25, 4.0], doc, "", 1e-3, 1e3, log=True)


def perturbation_schema(max_force: list, spread: float, **extra) -> dict:
    """Magnitude uniform on [(1 - spread) P_max, P_max], P_max drawn per episode; directions."""
    return {
        "max_force": Param(
            "range", max_force, "P_max, the largest magnitude, drawn per episode", "N", 0.0, 1e4
        ),
        "spread": Param(
            "float", spread, "the magnitude is uniform on [(1 - spread) P_max, P_max]", "", 0.0, 1.0
        ),
        "directions": Param("int", 8, "number of equally spaced force directions", "", 1, 360),
        **extra,
        "duration": Param(
            "float", 0.2, "how long the force acts (simulated environments)", "s", 1e-3, 10.0
        ),
    }


def tolerance_schema() -> dict:
    """Return the schema of the perturbation test's tolerances."""
    return {
        "translation": Param(
            "float", 2e-4, "largest perturbation displacement survived", "m", 1e-6, 1.0
        ),
        "rotation": Param(
            "float", 0.05, "largest perturbation rotation survived", "rad", 1e-6, 3.0
        ),
    }


def simulation_timing_schema() -> dict:
    """Return the schema of the simulated environments' timing."""
    return {
        "physics_dt": Param(
            "float", 1e-3, "physics time step (simulated environments)", "s", 1e-5, 0.1
        ),
        "fast_forward": Param("bool", True, "advance holds analytically (simulated environments)"),
    }


def reward_schema(**extra) -> dict:
    """Return the schema of the reward terms both tasks share, and ``extra``."""
    return {
        "metric_weights": Param(
            "floats", [0.3, 0.3, 0.05], "w_1..w_3 of G1..G3 / reference", "", 0.0, 1e3, length=3
        ),
        "survival": Param("float", 1.0, "w_s, reward for surviving the perturbation", "", 0.0, 1e3),
        "time_cost": Param("float", 0.015, "c_t, cost per second of preload", "1/s", 0.0, 1e3),
        **extra,
    }


# --- observed episode quantities ---------------------------------------------------------------


class ObservedQuantities(list):
    """:func:`resolve_observed`'s ``[(name, bounds, log)]``, with a batch's constant columns.

    A list as before (iterated, indexed; complete when built: the columns are cached on first
    use); a batch of episodes draws and normalizes all its quantities in a few whole-block
    operations with the columns (the same operations on the same numbers as :func:`draw` and
    :func:`to_unit` one quantity at a time). A mix of linear and log-scaled quantities, and a
    fixed one's normalization, take the one-by-one path.
    """

    @functools.cached_property
    def _columns(self):
        """``(kind, low, span or ratio, unit offset, unit span)``, columns; None: one by one."""
        if not self:
            return None
        lows = np.array([bounds[0] for _, bounds, _ in self], dtype=float)[:, None]
        highs = np.array([bounds[1] for _, bounds, _ in self], dtype=float)[:, None]
        logs = [log for _, _, log in self]
        fixed = bool((highs == lows).any())
        if not any(logs):  # low + u (high - low); to_unit: 2 (v - low) / (high - low) - 1
            return ("linear", lows, highs - lows, lows, None if fixed else highs - lows)
        if all(logs):  # low (high / low)^u (a fixed one: ratio 1, the same low)
            # to_unit takes the bounds' logs with the math module: the same constants
            log_lows = [math.log(bounds[0]) for _, bounds, _ in self]
            log_highs = [math.log(bounds[1]) for _, bounds, _ in self]
            spans = [high - low for high, low in zip(log_highs, log_lows, strict=True)]
            unit = None if fixed else np.array(spans)[:, None]
            return ("log", lows, highs / lows, np.array(log_lows)[:, None], unit)
        return None

    def draw_rows(self, u) -> dict | None:
        """Return :func:`draw_observed` of a batch block ``u`` (rows of uniforms), or None."""
        columns = self._columns
        if columns is None or type(u) is not np.ndarray or u.ndim != 2:
            return None
        kind, lows, scale = columns[:3]
        rows = u[: len(self)]
        values = lows + rows * scale if kind == "linear" else lows * scale**rows
        return {name: values[i] for i, (name, _, _) in enumerate(self)}

    def unit_rows(self, params: dict) -> list | None:
        """Return :func:`observe_quantities` of a batch as rows of one block, or None."""
        columns = self._columns
        if columns is None or columns[4] is None:
            return None
        values = [params[name] for name, _, _ in self]
        if not all(type(v) is np.ndarray and v.ndim == 1 for v in values):
            return None
        block = np.array(values)
        kind, offset, span = columns[0], columns[3], columns[4]
        if kind == "log":
            np.log(block, out=block)
        return list(2.0 * (block - offset) / span - 1.0)


def resolve_observed(config: dict, observed) -> ObservedQuantities:
    """``[(name, bounds, log)]`` of ``(name, config path, log)`` declarations."""
    out = ObservedQuantities()
    for name, path, log in observed:
        value = config
        for key in path:
            value = value[key]
        out.append((name, value, log))
    return out


def draw_observed(observed: list, u) -> dict:
    """Return the observed quantities of an episode from the first uniforms of ``u``.

    ``u``: floats (one episode), or rows of uniforms (a batch; a 2-D block draws at once).
    """
    if isinstance(observed, ObservedQuantities):
        rows = observed.draw_rows(u)
        if rows is not None:
            return rows
    return {name: draw(u[i], bounds, log) for i, (name, bounds, log) in enumerate(observed)}


def draw_perturbation(u_direction, u_magnitude, max_force, config: dict):
    """Direction (rad, one of ``config["directions"]``) and magnitude (N) of a perturbation."""
    n_dir = config["directions"]
    k = u_direction * n_dir
    k = math.floor(k) if isinstance(k, float) else np.floor(k)
    return (2.0 * math.pi / n_dir) * k, (1.0 - config["spread"] * u_magnitude) * max_force


def observe_quantities(observed: list, params: dict, xp=NUMPY) -> list:
    """Return normalized observation entries (each in [-1, 1]) of the observed quantities."""
    if xp is not SCALAR and isinstance(observed, ObservedQuantities):
        rows = observed.unit_rows(params)
        if rows is not None:
            return rows
    return [to_unit(params[name], bounds, log, xp) for name, bounds, log in observed]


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
    # halving is exact: the same number as low + 0.5 (u + 1) (high - low), one array product less
    return low + (u + 1.0) * (0.5 * (high - low))


def grid_index_of(u, last: int):
    """Return the index in ``0..last`` of the grid point nearest ``u`` in [-1, 1], as a float."""
    position = (u + 1.0) * (0.5 * last)  # (the same number as 0.5 (u + 1) last)
    if isinstance(position, float):
        return float(math.floor(position + 0.5))
    return np.floor(position + 0.5)


def command_of(u):
    """Return KEEP (0, ``u`` < -1/3), REGRASP (1, in [-1/3, 1/3]) or LIFT (2, > 1/3), a float."""
    if isinstance(u, float):
        return 1.0 * (u >= -1.0 / 3.0) + 1.0 * (u > 1.0 / 3.0)
    return np.add(u >= -1.0 / 3.0, u > 1.0 / 3.0, dtype=float)  # the two flags summed at once


def draw(u, bounds: tuple[float, float], log: bool = False):
    """Return a uniform (or log-uniform) draw in ``bounds`` from a uniform ``u`` in [0, 1)."""
    low, high = bounds
    if log and high > low:
        return low * (high / low) ** u
    return low + u * (high - low)


# --- quasi-static survival of a perturbation ---------------------------------------------------


def _deformation(x, z, nx, nz, displacement):
    """Return the normal, tangential and rotational deformation of a contact for a displacement."""
    dx, dz, dtheta = displacement
    ux = dx + dtheta * z
    uz = dz - dtheta * x
    if is_zero(nz):  # normal along +-x
        # arrays with a unit normal (parallel jaws): a sign, no product (floats: the product
        # is as cheap as the test)
        if type(ux) is np.ndarray and type(nx) is float and (nx == 1.0 or nx == -1.0):
            return (ux, uz, dtheta) if nx == 1.0 else (-ux, -uz, dtheta)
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
    total=False,
    planned_z=0.0,
    tol_z=None,
    with_holds=False,
    planned_x=0.0,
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

    ``total=True`` bounds the object's whole displacement in the hand instead, the sag under
    the weight included, relative to a planned displacement ``(planned_x, planned_z)`` (what a
    placement compensates): ``|d_g,x - planned_x + P d_1,x|`` and
    ``|d_g,z - planned_z + P d_1,z|`` within the translation tolerance (``tol_z`` for the
    second, if given; ``inf`` drops it), ``|d_g,theta + P d_1,theta|`` within the rotation
    tolerance (a placement's clearance).

    ``with_holds=True`` returns also whether the grasp carries the weight alone (the contact
    conditions at ``P = 0``, :func:`holds_load`), from the same solve.
    """
    d_g, d_1 = planar_solve(entries, gravity_wrench, direction, xp=xp)
    if total:
        constraints = []
        tol_z = tol_translation if tol_z is None else tol_z
        sag = (d_g[0] - planned_x, d_g[1] - planned_z, d_g[2])
        for axis, tol in ((0, tol_translation), (1, tol_z), (2, tol_rotation)):
            if tol == math.inf:
                continue
            constraints.append((tol - sag[axis], -d_1[axis]))
            constraints.append((tol + sag[axis], d_1[axis]))
    else:
        constraints = [
            (tol_translation, -xp.hypot(d_1[0], d_1[1])),
            (tol_rotation, -xp.abs(d_1[2])),
        ]
    margin = None
    for x, z, nx, nz, k_n, k_t, k_m, f_n, mu, a in contacts:
        en_g, et_g, em_g = _deformation(x, z, nx, nz, d_g)
        en_1, et_1, em_1 = _deformation(x, z, nx, nz, d_1)
        conditions, at_rest = contact_conditions(
            (f_n - k_n * en_g, -k_n * en_1),
            (k_t * et_g, k_t * et_1),
            (k_m * em_g, k_m * em_1),
            mu,
            a,
        )
        constraints.extend(conditions)
        if with_holds:
            slack = _grip_slack(*at_rest, xp)
            margin = slack if margin is None else xp.minimum(margin, slack)
    low, high = xp.feasible_interval(constraints)
    if with_holds:
        return low, high, d_g, d_1, 1.0 * (margin >= 0)
    return low, high, d_g, d_1


def mirror_pads_interval(
    pad,
    half_width,
    offset,
    weight,
    direction,
    tol_translation,
    tol_rotation,
    xp=NUMPY,
    planned_z=0.0,
    tol_z=None,
    with_holds=False,
):
    """:func:`survival_interval` with ``total=True`` of two equal pads, in closed form.

    The grasp of :func:`two_finger_contacts`: pads ``pad = (K_n, K_t, K_m, F_n, mu, a)`` on the
    sides ``x = +-w`` (``half_width``) at height ``X`` (``offset``), the object's weight
    ``weight`` (N) down and a perturbation ``P (cos psi, sin psi, 0)`` (``direction`` the pair
    ``(cos psi, sin psi)``). Its stiffness ``K = 2 [[K_n, 0, K_n X], [0, K_t, 0], [K_n X, 0,
    K_n X^2 + K_t w^2 + K_m]]`` decouples (Eqs. 21, 26), so the displacements are

    - under the weight ``d_g = (0, -W / (2 K_t), 0)``: a pure sag;
    - per newton of the perturbation ``d_theta = -X cos psi / (2 (K_t w^2 + K_m))``,
      ``d_z = sin psi / (2 K_t)``, ``d_x = cos psi / (2 K_n) - X d_theta``,

    and the pads' forces are linear in ``P``: normal ``F_n +- (P cos psi) / 2`` (the pad at
    ``+w`` first), tangential ``+-W / 2 + P (-+sin psi / 2 + K_t w d_theta)``, torsional
    ``P K_m d_theta``. The same conditions as :func:`survival_interval` on these closed forms
    (the same numbers up to rounding: the general solve is ~3x the operations; this is the
    Preload tasks' hot path). Returns ``(low, high, d_g, d_1)``, and ``holds`` with
    ``with_holds``.
    """
    k_n, k_t, k_m, f_n, mu, a = pad
    cos, sin = direction
    d_theta = -0.5 * offset * cos / (k_t * half_width * half_width + k_m)
    d_z = 0.5 * sin / k_t
    d_x = 0.5 * cos / k_n - offset * d_theta
    sag = -0.5 * weight / k_t
    # constant terms as full arrays once: a batch stacks its constraints (feasible_interval)
    zero = 0.0 * d_x
    d_g, d_1 = (zero, sag, zero), (d_x, d_z, d_theta)
    tol_z = tol_translation if tol_z is None else tol_z
    tol_x = tol_translation + zero
    constraints = [(tol_x, -d_x), (tol_x, d_x)]
    if tol_z != math.inf:
        sag_z = sag - planned_z
        constraints += [(tol_z - sag_z, -d_z), (tol_z + sag_z, d_z)]
    if tol_rotation != math.inf:
        tol_theta = tol_rotation + zero
        constraints += [(tol_theta, -d_theta), (tol_theta, d_theta)]
    normal_b = 0.5 * cos  # the pad at +w; the other's is its negative
    twist_arm = (k_t * half_width) * d_theta
    half_sin = 0.5 * sin
    shear_b = (twist_arm - half_sin, twist_arm + half_sin)  # per newton, the pad at +w first
    shear_g = 0.5 * weight  # the pad at +w carries +W/2, the other -W/2
    mu_m = TORSION_FRICTION_FACTOR * mu * a
    friction, twist_friction = mu * f_n, mu_m * f_n  # no torque under the weight alone
    normal_a, twist_a = f_n + zero, twist_friction + zero
    torque_b = k_m * d_theta
    for sign, shear_1 in ((1.0, shear_b[0]), (-1.0, shear_b[1])):
        n_b = sign * normal_b
        slip_b, twist_b = mu * n_b, mu_m * n_b
        constraints += [
            (normal_a, n_b),
            (friction - sign * shear_g, slip_b - shear_1),
            (twist_a, twist_b - torque_b),
            (friction + sign * shear_g, slip_b + shear_1),
            (twist_a, twist_b + torque_b),
        ]
    low, high = xp.feasible_interval(constraints)
    if with_holds:
        margin = _grip_slack(f_n, friction, shear_g, twist_friction, zero, xp)
        return low, high, d_g, d_1, 1.0 * (margin >= 0)
    return low, high, d_g, d_1


def perturbation_test(entries, contacts, params: dict, tolerance: dict, xp=NUMPY, direction=None):
    """:func:`survival_interval` of an episode's test: its weight, its (or a given) direction.

    Returns ``{"survival_low", "survival_high", "creep_displacement", "unit_displacement"}``:
    the survived magnitudes, the sag under the weight and the displacement per newton of the
    perturbation (m).
    """
    psi = params["direction"] if direction is None else direction
    low, high, d_g, d_1 = survival_interval(
        entries,
        contacts,
        (0.0, -params["mass"] * GRAVITY, 0.0),
        (xp.cos(psi), xp.sin(psi), 0.0),
        tolerance["translation"],
        tolerance["rotation"],
        xp,
    )
    return {
        "survival_low": low,
        "survival_high": high,
        "creep_displacement": xp.hypot(d_g[0], d_g[1]),
        "unit_displacement": xp.hypot(d_1[0], d_1[1]),
    }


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
        mu_m = TORSION_FRICTION_FACTOR * mu * a
        slack = _grip_slack(normal, mu * normal, k_t * e_t, mu_m * normal, k_m * e_m, xp)
        margin = slack if margin is None else xp.minimum(margin, slack)
    return 1.0 * (margin >= 0)


def contact_conditions(normal, shear, torque, mu, a) -> tuple:
    """Return one contact's five conditions ``(a, b)``, each ``a + b P >= 0``, and its rest.

    ``normal``, ``shear``, ``torque``: the contact's normal force ``N``, tangential load
    ``K_t e_t`` and torque ``K_m e_m`` as ``(under the weight, per newton of P)``; ``mu`` the
    friction coefficient, ``a`` the contact radius (m). The conditions of
    :func:`survival_interval`: ``N >= 0``, ``|K_t e_t| <= mu N``, ``|K_m e_m| <= mu_m N``
    (``mu_m = (3 pi / 16) mu a``), each sign apart. Also returns the loads at ``P = 0``,
    ``(N, mu N, K_t e_t, mu_m N, K_m e_m)``, for :func:`_grip_slack`.
    """
    normal_a, normal_b = normal
    shear_g, shear_1 = shear
    torque_g, torque_1 = torque
    mu_m = TORSION_FRICTION_FACTOR * mu * a
    # each product once: the two signs of a slip are a difference and a sum (exactly the
    # same numbers as subtracting -1 times the product)
    slip_a, slip_b = mu * normal_a, mu * normal_b
    twist_a, twist_b = mu_m * normal_a, mu_m * normal_b
    conditions = (
        (normal_a, normal_b),
        (slip_a - shear_g, slip_b - shear_1),
        (twist_a - torque_g, twist_b - torque_1),
        (slip_a + shear_g, slip_b + shear_1),
        (twist_a + torque_g, twist_b + torque_1),
    )
    return conditions, (normal_a, slip_a, shear_g, twist_a, torque_g)


def write_contact_conditions(a, b, normal, shear, torque, mu, mu_m) -> tuple:
    """Write :func:`contact_conditions` but ``N >= 0`` of p contacts stacked, into ``a``, ``b``.

    The batch form: ``normal``, ``shear``, ``torque`` are ``(under the weight, per newton)``
    pairs of ``(p, N)`` blocks (or what broadcasts to them), ``mu`` the friction coefficient and
    ``mu_m = (3 pi / 16) mu a`` the torsional one; ``a``, ``b`` ``(4 p, N)`` rows of the
    constraints' stacks (slip, twist, each sign). The same operations on the same numbers as
    :func:`contact_conditions`, a call per block instead of per contact. Returns the loads at
    rest ``(mu N, mu_m N)`` for :func:`_grip_slack`.
    """
    normal_a, normal_b = normal
    shear_g, shear_1 = shear
    torque_g, torque_1 = torque
    p = len(a) // 4
    slip_a, slip_b = mu * normal_a, mu * normal_b
    twist_a, twist_b = mu_m * normal_a, mu_m * normal_b
    np.subtract(slip_a, shear_g, out=a[:p])
    np.subtract(slip_b, shear_1, out=b[:p])
    np.subtract(twist_a, torque_g, out=a[p : 2 * p])
    np.subtract(twist_b, torque_1, out=b[p : 2 * p])
    np.add(slip_a, shear_g, out=a[2 * p : 3 * p])
    np.add(slip_b, shear_1, out=b[2 * p : 3 * p])
    np.add(twist_a, torque_g, out=a[3 * p :])
    np.add(twist_b, torque_1, out=b[3 * p :])
    return slip_a, twist_a


def is_batch(values, shape: tuple) -> bool:
    """Whether ``values`` are floats and arrays of the one-dimensional ``shape`` (a batch's)."""
    return len(shape) == 1 and all(getattr(v, "shape", ()) in ((), shape) for v in values)


def _grip_slack(normal, friction, shear, twist_friction, torque, xp):
    """Return a contact's least margin: normal force, slip and twist slip (>= 0: it holds).

    ``friction = mu N`` and ``twist_friction = mu_m N`` bound the tangential force ``shear``
    (``K_t e_t``) and the torque ``torque`` (``K_m e_m``).
    """
    return xp.minimum(xp.minimum(normal, friction - xp.abs(shear)), twist_friction - xp.abs(torque))


def survival_probability(low, high, p_max, spread=1.0, xp=NUMPY):
    """P(low <= P <= high) for a magnitude ``P`` uniform on [(1 - spread) p_max, p_max].

    A degenerate range (``p_max = 0`` or ``spread = 0``) is the point ``P = p_max``; ``p_max``
    may be an array (one per environment) when ``spread > 0`` and it is positive.
    """
    top = p_max
    bottom = (1.0 - spread) * p_max
    width = top - bottom
    # (a float's test first: np.ndim costs a single environment's step a few microseconds)
    degenerate = width == 0 if type(width) is float else (np.ndim(width) == 0 and width == 0)
    if spread == 0 or degenerate:
        return 1.0 * (low <= top) * (high >= top)
    covered = xp.minimum(high, top) - xp.maximum(low, bottom)
    return xp.maximum(covered, 0.0) / width


def metric_term(g, reference, weights):
    """Weighted sum of the metrics normalized by a reference grasp: ``sum_i w_i G_i / G_i_ref``."""
    return sum(w * gi / ri for gi, ri, w in zip(g, reference, weights, strict=True))


def where_needed(mask, compute, fill: dict, xp) -> dict:
    """``compute`` only where ``mask`` holds; ``fill`` elsewhere.

    ``compute(pick)`` receives ``pick``, which restricts any value (array, dict or tuple of them)
    to the selected environments: a batch evaluates the expensive tests for the few
    environments that need them, a single environment skips them when not needed.
    """
    if xp is SCALAR:
        return compute(lambda value: value) if mask else dict(fill)
    # (a comparison and a bool nonzero: ~3x cheaper than np.flatnonzero of the float mask)
    index = (np.asarray(mask) != 0).ravel().nonzero()[0]
    if index.size == np.size(mask):  # every environment: no picking
        shape = np.shape(mask)
        return {key: np.full(shape, v, dtype=float) for key, v in compute(lambda v: v).items()}
    values = list(fill.values())
    if any(values):  # the outcomes' rows, filled in one write
        block = np.empty((len(fill), np.size(mask)))
        block[...] = np.array(values, dtype=float)[:, None]
    else:  # all zero (the tasks' fills): zeroed memory, half the time
        block = np.zeros((len(fill), np.size(mask)))
    out = dict(zip(fill, block.reshape(len(fill), *np.shape(mask)), strict=True))
    if index.size:

        def pick(value):
            kind = type(value)
            if kind is np.ndarray:
                return value[index] if value.ndim else value
            if kind is tuple:
                return tuple([pick(v) for v in value])
            if kind is dict:
                return {k: pick(v) for k, v in value.items()}
            return value

        for key, value in compute(pick).items():
            out[key][index] = value
    return out
