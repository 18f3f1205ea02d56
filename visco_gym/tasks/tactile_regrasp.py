"""The Tactile Regrasp task: feel fingertip 1 creep, regrasp for the insertion, correct the drift.

Three fingertips hold a sphere in the vertical x-z plane, as in the Regrasp task (paper
§III-C): fingertip 1 at ``phi = pi/2`` (contact ``(r, 0)``) balances fingertips 2-3 at
``phi = 3 pi/2 -+ theta``, ``F_1 = 2 F cos(theta)``. Fingertip 1 carries a GelSight-type pad
whose material is hidden: each episode draws its stiffness scale and creep time scale
(:mod:`visco_gym.tasks.tactile`). Fingertips 2-3 are elastic and known.

Physics beyond the Regrasp task:

- **in-hand drift**: fingertips 2-3 are force-controlled and fingertip 1 is the fixed thumb, so
  the object moves toward fingertip 1 (+x) by the growth of its pad's indentation
  ``F_1 / K_n1(t)`` (the creep, Eqs. 14, 19) and by its change when a regrasp changes ``F_1``.
  The robot localized the object when the hand closed (t = 0); the drift is measured from there;
- **the insertion**: after a transport of known duration ``T`` the object is pressed into a
  fixture with a press force of known nominal magnitude ``P`` along the fixture axis ``psi``
  (both observed; the realized press is uniform on ``[(1 - spread) P, P]``). It succeeds when the
  grasp holds (no separation, no slip) and the object's whole displacement in the hand (the
  drift, the sag under the weight, the press's deflection) minus the robot's correction
  ``(c_x, c_z)`` stays within the fixture's clearance per axis, its rotation within tolerance:
  :func:`~visco_gym.tasks.common.survival_interval` with ``total=True``.

Timeline, one decision per control interval Δ; the hand has closed at the episode's first
grasp angle ``theta_0`` (drawn on the grid: wherever the object could be reached), the object
supported, and the pad has read the first contact (t = 0):

1. **preload**: keep (wait one interval), **regrasp** fingertips 2-3 to a grid angle (takes
   ``regrasp.duration``; they slide at ``regrasp.hold_fraction`` of the force meanwhile; the
   object rests on its support, decisions wait for the move) or **lift** (no time; the weight
   loads the contacts). The lift is forced once the preload reaches ``timing.max_preload``;
2. **lifted**: hold one interval or **insert** with the action's correction; forced after
   ``timing.max_hold``. The insertion comes ``T`` later, with ages ``t_n = t_p + t_h + T``,
   ``t_t = t_h + T``; the episode ends.

A reading comes after every interval (and after the lift): fingertip 1's indentation
``F_1 / K_n1``, contact radius ``a_1``, the pad's shear deflection under the weight (after the
lift) and the force ``F_1``, with the sensor's noise and quantum.

Why touch pays: the drift at the insertion spans several clearances over the material prior,
and the grasp angle that keeps the press's deflection inside the clearance depends on fingertip
1's stiffness at that time. Why regrasping pays: the first grasp is wherever the object could be
reached, rarely where the insertion wants it.

Reward: ``-c_t`` per second of preload, hold and transport, ``-c_r`` per regrasp, ``w_s`` for a
successful insertion.
"""

from __future__ import annotations

import math
from typing import TypedDict

import numpy as np
from gymnasium import spaces

from ..constants import GRAVITY
from ..model import Material
from ..model.backend import NUMPY, SCALAR
from ..model.contact import contact_radius_from_g, stiffness_from_contact_radius
from ..model.grasp import planar_metrics
from . import common, regrasp, tactile
from .base import StepResult, Task, TaskSpec
from .config import Param
from .regrasp import KEEP, LIFT, REGRASP
from .rng import stream_key

SCHEMA = {
    "material": common.material_param(
        "nominal material of fingertip 1's pad (preset, moduli or YAML file; a list: drawn "
        "per episode)"
    ),
    "others_modulus": regrasp.SCHEMA["others_modulus"],
    "creep": common.CREEP,
    "fingertip_radius": common.FINGERTIP_RADIUS,
    "hidden": tactile.hidden_material_schema(),
    "force": Param("range", [3.0, 10.0], "grasp force F of fingertips 2-3", "N", 1e-3, 1e4),
    "object": regrasp.SCHEMA["object"],
    "theta": {
        "initial": Param(
            "range",
            [0.6, 1.3],
            "the first grasp: a grid angle in this range, uniform (wherever the object could "
            "be reached)",
            "rad",
            0.01,
            3.1,
        ),
        "range": regrasp.SCHEMA["theta"]["range"],
        "grid": regrasp.SCHEMA["theta"]["grid"],
    },
    "regrasp": regrasp.SCHEMA["regrasp"],
    "insertion": {
        "press": Param(
            "range",
            [5.0, 15.0],
            "nominal press force P of the insertion (a press fit)",
            "N",
            1e-3,
            1e4,
        ),
        "spread": Param(
            "float",
            0.5,
            "the realized press is uniform on [(1 - spread), 1] times P",
            "",
            0.0,
            1.0,
            open_low=True,
        ),
        "axis": Param(
            "range",
            [-math.pi, math.pi],
            "direction of the press on the object in the grasp plane (0: +x, toward fingertip 1)",
            "rad",
            -math.pi,
            math.pi,
        ),
        "transport": Param(
            "range",
            [0.5, 2.0],
            "transport time T to the fixture (the line's motion)",
            "s",
            0.0,
            1e3,
        ),
    },
    "placement": {
        "translation": Param(
            "float",
            1.5e-4,
            "fixture clearance: largest displacement in the hand, per axis",
            "m",
            1e-6,
            1.0,
        ),
        "rotation": Param(
            "float", 0.05, "fixture clearance: largest rotation in the hand", "rad", 1e-6, 3.0
        ),
    },
    "sensor": tactile.sensor_schema(),
    "action": {
        "correction": Param(
            "range",
            [-0.003, 0.003],
            "placement correction per axis (x, z): the fixture pose moved by the predicted "
            "displacement",
            "m",
            -1.0,
            1.0,
        ),
    },
    "timing": {
        "control_interval": Param(
            "float", 0.25, "time between decisions (and readings), Δ", "s", 1e-3, 100.0
        ),
        "max_preload": Param("float", 5.0, "the lift is forced after this preload", "s", 0.0, 1e4),
        "max_hold": Param(
            "float", 2.0, "the insertion is forced after this hold in the air", "s", 0.0, 1e4
        ),
        **common.simulation_timing_schema(),
    },
    "reward": {
        "success": Param("float", 1.0, "w_s, reward of a successful insertion", "", 0.0, 1e3),
        "time_cost": Param(
            "float", 0.05, "c_t, cost per second of preload, hold and transport", "1/s", 0.0, 1e3
        ),
        "regrasp_cost": Param("float", 0.02, "c_r, cost per regrasp", "", 0.0, 1e3),
    },
}

# Observed episode quantities, in observation order: (name, config path, log-scaled).
OBSERVED = (
    ("force", ("force",), False),
    ("radius", ("object", "radius"), False),
    ("mass", ("object", "mass"), False),
    ("friction", ("object", "friction"), False),
    ("press", ("insertion", "press"), False),
    ("axis", ("insertion", "axis"), False),
    ("transport", ("insertion", "transport"), False),
)
HIDDEN = (
    ("stiffness_scale", ("hidden", "stiffness_scale"), True),
    ("time_scale", ("hidden", "time_scale"), True),
)
# observed, hidden, then the first grasp, the realized press fraction, the noise stream's key
RANDOM_SLOTS = len(OBSERVED) + len(HIDDEN) + 3
ACTIONS = ("command", "angle", "correction_x", "correction_z")


class TactileRegraspParams(TypedDict):
    """One episode's quantities (floats, or arrays over a batch); SI units."""

    force: float  # N, F of fingertips 2-3
    radius: float  # m, sphere radius
    mass: float  # kg
    friction: float
    press: float  # N, nominal press force
    axis: float  # rad, the press's direction on the object
    transport: float  # s
    stiffness_scale: float  # hidden
    time_scale: float  # hidden: gamma
    initial_index: float  # grid index of the first grasp
    press_fraction: float  # realized press / nominal
    noise_key: float  # the sensor noise stream
    effective_radius: float  # m, of every contact
    initial_indentation: float  # m, fingertip 1's indentation at the close (the drift's zero)
    initial_radius: float  # m, fingertip 1's contact radius at the close
    elastic_contact_radius: float  # m, fingertips 2-3 at the full force
    elastic_k_n: float  # N/m
    elastic_k_t: float  # N/m
    elastic_k_m: float  # N m/rad


# the progress entries of the observation, in order (TactileRegraspTask.observe_state)
PROGRESS = ("step", "lifted", "theta_index", "move_left", "target_index")
# what an insertion reads of an episode, its grasp given (TactileRegraspTask._insertion)
INSERTION_PARAMS = ("mass", "axis", "press", "press_fraction")


class TactileInsertion(TypedDict):
    """The insertion's terms of a grasp (:meth:`TactileRegraspTask.insertion_terms`)."""

    holds: float  # 1.0 where the grasp carries the weight
    f_low: float  # the realized press fractions the contact conditions and rotation admit
    f_high: float
    x_0: float  # m, displacement in the hand before the press: drift plus sag, x
    z_0: float  # m, z
    b_x: float  # m per unit press fraction, x
    b_z: float  # m per unit press fraction, z


def radial_entries(radius, cos, sin, first, others) -> tuple:
    """Return the planar entries of K of fingertip 1 opposite a mirror pair, written out.

    Fingertip 1 at ``(r, 0)`` pressing along ``-x``, fingertips 2-3 at ``(-r cos, -+r sin)``
    pressing toward the centre (``r`` the object's radius); ``first`` and ``others`` their
    ``(K_n, K_t, K_m)``. Every normal passes through the centre and the pair is symmetric, so
    (Eqs. 21, 26) ``K_xz = K_x theta = 0`` (plain floats: the solves and metrics skip them),
    ``K_xx = K_n1 + 2 (K_n2 cos^2 + K_t2 sin^2)``, ``K_zz = K_t1 + 2 (K_n2 sin^2 + K_t2 cos^2)``,
    ``K_z theta = r (2 K_t2 cos - K_t1)``, ``K_theta theta = r^2 (K_t1 + 2 K_t2) + K_m1 + 2 K_m2``:
    :func:`~visco_gym.model.grasp.planar_entries` of the three contacts up to rounding (which
    leaves ~1e-16 relative in the two zeros).
    """
    k_n1, k_t1, k_m1 = first
    k_n2, k_t2, k_m2 = others
    cos_2, sin_2 = cos * cos, sin * sin
    return (
        k_n1 + 2.0 * (k_n2 * cos_2 + k_t2 * sin_2),
        0.0,
        0.0,
        k_t1 + 2.0 * (k_n2 * sin_2 + k_t2 * cos_2),
        radius * (2.0 * k_t2 * cos - k_t1),
        radius * radius * (k_t1 + 2.0 * k_t2) + k_m1 + 2.0 * k_m2,
    )


def radial_interval(entries, radial, weight, direction, tol_rotation, xp=NUMPY) -> tuple:
    """Return the insertion's survival interval of :func:`radial_entries`' grasp, in closed form.

    :func:`~visco_gym.tasks.common.survival_interval` with ``total=True`` and
    ``with_holds=True``, the translations unbounded (the insertion's clearance windows are
    taken in the press fraction instead, :meth:`TactileRegraspTask.admitted_fractions`).
    ``radial = (r, cos, sin, first, others)``: the object's radius, the grasp angle's cosine
    and sine, and ``(K_n, K_t, K_m, F_n, mu, a)`` of fingertip 1 and of each of fingertips
    2-3; ``weight`` (N) down, the press along ``direction = (cos psi, sin psi)``.

    K has ``K_xz = K_x theta = 0``, so ``d_x = w_x / K_xx`` and ``(d_z, d_theta)`` solve the
    2x2 block. Every normal passes through the centre, so the rotation deforms the fingertips
    only tangentially: fingertip 1 (normal ``-x``) ``e_n = -d_x``, ``e_t = r d_theta - d_z``;
    fingertips 2-3 (normals ``(cos, +-sin)``) ``e_n = cos d_x +- sin d_z``,
    ``e_t = cos d_z -+ sin d_x + r d_theta``; ``e_m = d_theta`` for all. The conditions are
    :func:`survival_interval`'s on these deformations. Returns ``(low, high, d_g, d_1, holds)``.
    """
    k_xx, _, _, k_zz, k_zt, k_tt = entries
    radius, cos, sin, first, others = radial
    c_psi, s_psi = direction
    inv_det = 1.0 / (k_zz * k_tt - k_zt * k_zt)
    dz_g = -weight * k_tt * inv_det  # under the weight (0, -W, 0): no x displacement
    dt_g = weight * k_zt * inv_det
    dx_1 = c_psi / k_xx  # per newton of the press
    dz_1 = s_psi * k_tt * inv_det
    dt_1 = -s_psi * k_zt * inv_det
    constraints = [(tol_rotation - dt_g, -dt_1), (tol_rotation + dt_g, dt_1)]
    margin = None
    rt_g, rt_1 = radius * dt_g, radius * dt_1
    sdz_g, cdz_g, cdx_1, sdx_1 = sin * dz_g, cos * dz_g, cos * dx_1, sin * dx_1
    sdz_1, cdz_1 = sin * dz_1, cos * dz_1
    shear_2 = cdz_1 + rt_1  # fingertips 2-3's tangential deformation, but for -+ sin d_x
    k_n1, k_t1, k_m1, f_1, mu, a_1 = first
    k_n2, k_t2, k_m2, f_2, _, a_2 = others
    # per fingertip: K_t, K_m, a, the normal force (under the weight, per newton), e_t (alike)
    n_g, n_2, n_3 = k_n2 * sdz_g, -k_n2 * (cdx_1 + sdz_1), -k_n2 * (cdx_1 - sdz_1)
    if xp is not SCALAR and common.is_batch(
        (f_1, f_2, k_n1, k_t1, k_m1, a_1, k_t2, k_m2, a_2, mu, n_2, n_3, dt_1, dx_1), np.shape(dz_g)
    ):
        return _radial_interval_stacked(
            (dz_g, dt_g, rt_g, cdz_g, n_g), (dx_1, dz_1, dt_1, rt_1, sdx_1, shear_2, n_2, n_3),
            first, others, tol_rotation,
        )  # fmt: skip
    pads = (
        (k_t1, k_m1, a_1, (f_1 + 0.0 * dz_g, k_n1 * dx_1), (rt_g - dz_g, rt_1 - dz_1)),
        (k_t2, k_m2, a_2, (f_2 - n_g, n_2), (cdz_g + rt_g, shear_2 - sdx_1)),
        (k_t2, k_m2, a_2, (f_2 + n_g, n_3), (cdz_g + rt_g, shear_2 + sdx_1)),
    )
    for k_t, k_m, a, normal, (e_t_g, e_t_1) in pads:
        conditions, at_rest = common.contact_conditions(
            normal, (k_t * e_t_g, k_t * e_t_1), (k_m * dt_g, k_m * dt_1), mu, a
        )
        constraints.extend(conditions)
        slack = common._grip_slack(*at_rest, xp)
        margin = slack if margin is None else xp.minimum(margin, slack)
    low, high = xp.feasible_interval(constraints)
    return low, high, (0.0 * dz_g, dz_g, dt_g), (dx_1, dz_1, dt_1), 1.0 * (margin >= 0)


def _radial_interval_stacked(under_weight, per_newton, first, others, tol_rotation) -> tuple:
    """:func:`radial_interval`'s conditions for a batch of grasps, the three fingertips stacked.

    The same operations on the same numbers as its loop over the fingertips, each on a
    ``(3, N)`` block instead of three ``(N,)`` arrays, written straight into the constraints'
    ``(17, N)`` stacks (the feasible interval does not depend on their order): half the numpy
    calls of the loop, on the insertion's hot path (measured: 113-123 us against 133-149 for
    the ~140 insertions of a step at x1024). Bitwise the loop's numbers.
    """
    dz_g, dt_g, rt_g, cdz_g, n_g = under_weight
    dx_1, dz_1, dt_1, rt_1, sdx_1, shear_2, n_2, n_3 = per_newton
    k_n1, k_t1, k_m1, f_1, mu, a_1 = first
    _, k_t2, k_m2, f_2, _, a_2 = others
    a, b = np.empty((2, 17, len(dz_g)))  # the constraints a + b P >= 0: rotation, then 5 x 3
    np.subtract(tol_rotation, dt_g, out=a[0])
    np.negative(dt_1, out=b[0])
    np.add(tol_rotation, dt_g, out=a[1])
    b[1] = dt_1
    normal_a, normal_b = a[2:5], b[2:5]  # N >= 0 of fingertips 1, 2, 3
    np.multiply(0.0, dz_g, out=normal_a[0])
    normal_a[0] += f_1
    np.subtract(f_2, n_g, out=normal_a[1])
    np.add(f_2, n_g, out=normal_a[2])
    np.multiply(k_n1, dx_1, out=normal_b[0])
    normal_b[1], normal_b[2] = n_2, n_3
    pads = np.empty((5, 3, len(dz_g)))  # K_t, K_m, a, e_t under the weight and per newton
    k_t, k_m, radius, e_t_g, e_t_1 = pads
    k_t[0], k_m[0], radius[0] = k_t1, k_m1, a_1
    k_t[1:], k_m[1:], radius[1:] = k_t2, k_m2, a_2
    np.subtract(rt_g, dz_g, out=e_t_g[0])
    np.add(cdz_g, rt_g, out=e_t_g[1])
    e_t_g[2] = e_t_g[1]
    np.subtract(rt_1, dz_1, out=e_t_1[0])
    np.subtract(shear_2, sdx_1, out=e_t_1[1])
    np.add(shear_2, sdx_1, out=e_t_1[2])
    shear_g, torque_g = k_t * e_t_g, k_m * dt_g
    slip_a, twist_a = common.write_contact_conditions(
        a[5:],
        b[5:],
        (normal_a, normal_b),
        (shear_g, k_t * e_t_1),
        (torque_g, k_m * dt_1),
        mu,
        common.TORSION_FRICTION_FACTOR * mu * radius,
    )
    margin = common._grip_slack(normal_a, slip_a, shear_g, twist_a, torque_g, NUMPY).min(axis=0)
    low, high = NUMPY.feasible_block(a, b)
    return low, high, (0.0 * dz_g, dz_g, dt_g), (dx_1, dz_1, dt_1), 1.0 * (margin >= 0)


class TactileRegraspTask(tactile.Sensed, Task):
    """Definition of the Tactile Regrasp task (hidden fingertip 1, touch, regrasp, insertion)."""

    name = "tactile_regrasp"
    schema = SCHEMA
    random_slots = RANDOM_SLOTS
    batch_starts = True  # its batch draw is one episode's, bitwise (test_analytic_envs)

    def __init__(self, config=None, **overrides):
        super().__init__(config, **overrides)
        cfg = self.config
        self.others = Material.elastic(cfg["others_modulus"], self.material.nu, "fingertips 2-3")
        self.creep = cfg["creep"]
        self.dt = cfg["timing"]["control_interval"]
        self.max_preload_steps = math.floor(cfg["timing"]["max_preload"] / self.dt + 1e-9)
        self.max_hold_steps = math.floor(cfg["timing"]["max_hold"] / self.dt + 1e-9)
        duration = cfg["regrasp"]["duration"]
        if abs(duration / self.dt - round(duration / self.dt)) > 1e-9:
            raise ValueError(
                "config key 'regrasp.duration': must be a whole number of control intervals "
                f"('timing.control_interval' {self.dt!r} s), got {duration!r}"
            )
        self.move_steps = round(duration / self.dt)
        low, high = cfg["theta"]["range"]
        if high >= math.pi / 2:
            raise ValueError(
                "config key 'theta.range': fingertip 1 balances 2 F cos(theta), "
                f"so theta < pi/2; got {high!r}"
            )
        self.thetas = np.linspace(low, high, cfg["theta"]["grid"])
        first_low, first_high = cfg["theta"]["initial"]
        reachable = np.flatnonzero(
            (self.thetas >= first_low - 1e-12) & (self.thetas <= first_high + 1e-12)
        )
        if reachable.size == 0:
            raise ValueError(
                "config key 'theta.initial': holds no angle of the grid "
                f"{[float(low), float(high)]!r} x {cfg['theta']['grid']}, got "
                f"{[first_low, first_high]!r}"
            )
        self.first_indices = (int(reachable[0]), int(reachable[-1]))
        self._cos_grid, self._sin_grid = np.cos(self.thetas), np.sin(self.thetas)
        # a fingertip sliding during a move presses with 1 + excess of the force: its a ~ F^(1/3)
        # scale from the one cube root (numpy's, as an array of the fraction would take it)
        self._hold_excess = cfg["regrasp"]["hold_fraction"] - 1.0
        self._hold_cbrt = float(np.cbrt(np.full(4, 1.0 + self._hold_excess))[0])
        self._cos_list, self._sin_list = self._cos_grid.tolist(), self._sin_grid.tolist()
        self.observed = common.resolve_observed(cfg, OBSERVED)
        self.hidden = common.resolve_observed(cfg, HIDDEN)
        self.correction_bounds = cfg["action"]["correction"]
        # the preload (a move under way at the limit finishes), the lift, the holds, the insert
        self.horizon = self.max_preload_steps + self.move_steps + self.max_hold_steps + 2
        n_theta = len(self.thetas) - 1  # each PROGRESS entry's full scale (lifted: 1)
        scale = [self.horizon, 1.0, n_theta, max(self.move_steps, 1), n_theta]
        self._progress_scale = np.array(scale, dtype=float)[:, None]
        self._progress_scale_list = [float(s) for s in scale]
        self.history = cfg["sensor"]["history"]
        t_high = cfg["insertion"]["transport"][1]
        preload_longest = (self.max_preload_steps + self.move_steps) * self.dt
        self.time_span = preload_longest + self.max_hold_steps * self.dt + t_high
        self.sensor = tactile.Sensor(
            cfg["sensor"],
            tactile.full_scale(self.materials, self._largest_readings_of),
            self.time_span,
            self.dt,
            pads=1,
        )
        self.scales = self.sensor.scales
        n_obs = 5 + self.sensor.width + len(OBSERVED) + 1
        self.observation_space = spaces.Box(-1.0, 1.0, (n_obs,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (len(ACTIONS),), np.float32)
        self.reference = (1.0, 1.0, 1.0)  # no metric term: the metrics are reported, not scored

    def _largest_readings_of(self, m) -> dict:
        """Largest noiseless readings of material ``m`` the config admits (see full_scale)."""
        cfg, creep = self.config, self.creep
        s_low = cfg["hidden"]["stiffness_scale"][0]
        g_min = m.equilibrium_ratio(creep)
        r_f = cfg["fingertip_radius"]
        r_low, r_high = cfg["object"]["radius"]
        roundest, flattest = 1.0 / (1.0 / r_f + 1.0 / r_low), 1.0 / (1.0 / r_f + 1.0 / r_high)
        f_high = 2.0 * cfg["force"][1] * float(self._cos_grid.max())
        f_low = 2.0 * cfg["force"][0] * float(self._cos_grid.min())
        a, *_ = tactile.pad_contact(m, creep, f_high, flattest, g_min, 1.0, s_low)
        _, k_n, *_ = tactile.pad_contact(m, creep, f_high, roundest, g_min, 1.0, s_low)
        _, _, k_t, _ = tactile.pad_contact(m, creep, f_low, roundest, g_min, g_min, s_low)
        weight = cfg["object"]["mass"][1] * GRAVITY
        return {
            "indentation": float(f_high / k_n),
            "radius": float(a),
            "shear": float(weight / k_t),  # pad 1 carries at most the weight tangentially
            "force": float(f_high),
        }

    # --- episodes -------------------------------------------------------------------------------
    def sample(self, u) -> TactileRegraspParams:
        """Draw an episode from ``RANDOM_SLOTS`` uniforms; derive its constant contact terms."""
        n_obs, n_hid = len(OBSERVED), len(HIDDEN)
        params = common.draw_observed(self.observed, u)
        params.update(common.draw_observed(self.hidden, u[n_obs : n_obs + n_hid]))
        first, last = self.first_indices
        k = first + u[n_obs + n_hid] * (last - first + 1)
        params["initial_index"] = 1.0 * (math.floor(k) if isinstance(k, float) else np.floor(k))
        params["press_fraction"] = 1.0 - self.config["insertion"]["spread"] * u[n_obs + n_hid + 1]
        params["noise_key"] = 1.0 * stream_key(u[n_obs + n_hid + 2])
        self.draw_material(params, u)
        xp = SCALAR if isinstance(u[0], float) else NUMPY
        return self.derive(params, xp)

    def derive(self, params: dict, xp=NUMPY) -> TactileRegraspParams:
        """Add an episode's constant contact terms to its drawn quantities (in place).

        The effective radius, the elastic fingertips' contact at the full force, fingertip 1's
        contact at the close (the drift's zero). Depends on the hidden material: the
        references call it for candidate materials (arrays broadcast).
        """
        params["effective_radius"] = 1.0 / (
            1.0 / self.config["fingertip_radius"] + 1.0 / params["radius"]
        )
        a_2, k_n2, k_t2, k_m2 = self.elastic_pad(params, params["force"], xp)
        params.update(
            {
                "elastic_contact_radius": a_2,
                "elastic_k_n": k_n2,
                "elastic_k_t": k_t2,
                "elastic_k_m": k_m2,
            }
        )
        cos, _ = self._trig(params["initial_index"], xp)
        force_0 = 2.0 * params["force"] * cos
        a_0, k_n0, _, _ = self.by_material(  # at the close: no creep yet, g = 1
            params,
            lambda m: tactile.pad_contact(
                m,
                self.creep,
                force_0,
                params["effective_radius"],
                1.0,
                1.0,
                params["stiffness_scale"],
                xp,
            ),
        )
        params["initial_indentation"] = force_0 / k_n0
        params["initial_radius"] = a_0
        return params

    def initial_state(self, params: dict, xp=NUMPY, reading=None) -> dict:
        """Return the start: closed at the first grasp, not lifted, the reading at t = 0.

        ``reading``: the sensor's first reading (``READING_FIELDS`` but the time) where a
        simulation took it; by default the closed form's.
        """
        zero = 0.0 * params["mass"]
        index = params["initial_index"]
        state = {
            "step": zero,
            "lifted": zero,
            "preload": zero,
            "held": zero,
            "theta_index": zero + index,
            "move_left": zero,
            "target_index": zero + index,
            **self.sensor.empty(zero),
        }
        force_1 = 2.0 * params["force"] * self._trig(index, xp)[0]
        if reading is None:
            true = [params["initial_indentation"], params["initial_radius"], zero, force_1]
            reading = self.sensor.read(true, params, zero, xp)
        self.sensor.push(state, self.sensor.normalized(reading, zero, xp), xp)
        return state

    def observe_state(self, state: dict, xp=NUMPY) -> list:
        """Return the progress entries, then the reading history."""
        if xp is SCALAR:  # one episode: one comprehension (half the time of the general case)
            pairs = zip(PROGRESS, self._progress_scale_list)  # noqa: B905 (Sensor.read)
            entries = [2.0 * state[key] / scale - 1.0 for key, scale in pairs]
            return entries + self.sensor.observe(state, xp)
        progress = [state[key] for key in PROGRESS]
        if all(type(v) is np.ndarray and v.ndim == 1 for v in progress):
            # a batch: the five entries as one block of columns, the same operations in place
            block = np.array(progress)
            block *= 2.0
            block /= self._progress_scale
            block -= 1.0
            return [block.T, *self.sensor.observe(state, xp)]
        scales = self._progress_scale_list
        return [
            *(2.0 * value / scale - 1.0 for value, scale in zip(progress, scales, strict=True)),
            *self.sensor.observe(state, xp),
        ]

    def observe_episode(self, params: dict, xp=NUMPY) -> list:
        """Return the observed quantities and the first grasp angle (the material is hidden)."""
        n_theta = len(self.thetas) - 1
        return [
            *common.observe_quantities(self.observed, params, xp),
            2.0 * params["initial_index"] / n_theta - 1.0,
        ]

    def decode_progress(self, observation) -> dict:
        """Return ``step``, ``lifted``, ``theta_index``, ``move_left``, ``target_index``."""
        obs = np.asarray(observation, dtype=np.float64)
        n_theta = len(self.thetas) - 1
        return {
            "step": round((obs[0] + 1.0) / 2.0 * self.horizon),
            "lifted": bool(obs[1] > 0),
            "theta_index": round((obs[2] + 1.0) / 2.0 * n_theta),
            "move_left": round((obs[3] + 1.0) / 2.0 * max(self.move_steps, 1)),
            "target_index": round((obs[4] + 1.0) / 2.0 * n_theta),
        }

    def decode_readings(self, observation) -> list:
        """Return the physical readings in an observation, newest first (times snapped to Δ)."""
        readings = self.sensor.decode(observation, 5)
        for reading in readings:
            snapped = round(reading["time"] / self.dt) * self.dt
            if abs(snapped - reading["time"]) <= 1e-6 * (self.time_span + self.dt):
                reading["time"] = snapped
        return readings

    def theta_index_of(self, unit_angle):
        """Return the grid index nearest to a normalized angle in [-1, 1]."""
        return common.grid_index_of(unit_angle, len(self.thetas) - 1)

    def command_of(self, unit_command):
        """KEEP (< -1/3), REGRASP (in [-1/3, 1/3]) or LIFT (> 1/3) for a normalized command."""
        return common.command_of(unit_command)

    def unit_action(self, command: int, index=None, correction=(0.0, 0.0)) -> np.ndarray:
        """Return the action in [-1, 1]^4 of ``command`` toward grid angle ``index``.

        ``command``: KEEP, REGRASP or LIFT (after the lift, LIFT inserts and KEEP holds);
        ``correction``: ``(c_x, c_z)`` in m; beyond its range it maps to the range's end, as
        the environment clips an action. A correction that is not a finite number is a
        ``ValueError``.
        """
        for axis, c in zip(("correction_x", "correction_z"), correction, strict=True):
            if not math.isfinite(c):
                raise ValueError(f"{axis} must be a finite number, got {c!r}")
        n = len(self.thetas) - 1
        angle = 0.0 if index is None else 2.0 * index / n - 1.0
        units = [common.to_unit(c, self.correction_bounds, xp=SCALAR) for c in correction]
        values = [{KEEP: -1.0, REGRASP: 0.0, LIFT: 1.0}[command], angle, *units]
        return np.clip(np.array(values, dtype=np.float32), -1.0, 1.0)

    # --- physics --------------------------------------------------------------------------------
    def _trig(self, index, xp):
        """``(cos, sin)`` of grid angles by lookup."""
        if xp is SCALAR:
            i = int(index)
            return self._cos_list[i], self._sin_list[i]
        i = np.asarray(index).astype(np.intp)
        return self._cos_grid[i], self._sin_grid[i]

    def pad(self, params: dict, force, t_n, t_t, xp=NUMPY):
        """Return ``(a, K_n, K_t, K_m)`` of fingertip 1's pad at ages ``t_n``, ``t_t`` (s)."""
        return self.hidden_pad(params, force, t_n, t_t, params["effective_radius"], xp)

    def elastic_pad(self, params: dict, force, xp=NUMPY):
        """Return ``(a, K_n, K_t, K_m)`` of an elastic fingertip 2-3 at normal force ``force``."""
        a = contact_radius_from_g(
            self.others, self.creep, force, params["effective_radius"], 1.0, xp
        )
        return (a, *stiffness_from_contact_radius(self.others, self.creep, a, 1.0, 1.0, 1.0))

    def grasp(
        self, params: dict, index, fraction, t_n, t_t, xp=NUMPY, cos_sin=None, cbrt_fraction=None
    ):
        """Return the planar entries and contacts of the grasp at grid angle ``index``.

        Fingertips 2-3 press with ``fraction`` of the grasp force (1 but during a move),
        fingertip 1 balances them. Contacts are ``(x, z, n_x, n_z, K_n, K_t, K_m, F_n, mu, a)``;
        the entries are :func:`radial_entries`. ``cbrt_fraction``: the fraction's cube root,
        if known.
        """
        r, mu = params["radius"], params["friction"]
        cos, sin = self._trig(index, xp) if cos_sin is None else cos_sin
        force = params["force"] * fraction
        force_1 = 2.0 * force * cos
        a_1, k_n1, k_t1, k_m1 = self.pad(params, force_1, t_n, t_t, xp)
        a_2, k_n2, k_t2, k_m2 = (
            params["elastic_contact_radius"],
            params["elastic_k_n"],
            params["elastic_k_t"],
            params["elastic_k_m"],
        )
        if not (isinstance(fraction, float) and fraction == 1.0):  # a ~ F^(1/3), K_m ~ a^3
            scale = xp.cbrt(fraction) if cbrt_fraction is None else cbrt_fraction
            a_2, k_n2, k_t2, k_m2 = a_2 * scale, k_n2 * scale, k_t2 * scale, k_m2 * fraction
        contacts = (
            (r, 0.0, -1.0, 0.0, k_n1, k_t1, k_m1, force_1, mu, a_1),
            (-r * cos, -r * sin, cos, sin, k_n2, k_t2, k_m2, force, mu, a_2),
            (-r * cos, r * sin, cos, -sin, k_n2, k_t2, k_m2, force, mu, a_2),
        )
        return radial_entries(r, cos, sin, (k_n1, k_t1, k_m1), (k_n2, k_t2, k_m2)), contacts

    def drift(self, params: dict, contacts):
        """Return the object's drift toward fingertip 1 since the close (m): ``dF/K_n`` growth."""
        pad_1 = contacts[0]
        return pad_1[7] / pad_1[4] - params["initial_indentation"]

    def pad_shear(self, params: dict, entries, contacts, xp=NUMPY):
        """Return fingertip 1's tangential deflection under the weight (m, positive: sagging).

        ``entries``: the grasp's :func:`radial_entries` (``K_xz = K_x theta = 0``), so the
        weight ``W`` moves the object in the ``(z, theta)`` block alone, ``d_z = -W K_theta
        theta / D`` and ``d_theta = W K_z theta / D`` (``D = K_zz K_theta theta - K_z theta^2``),
        and fingertip 1 at ``(r, 0)``, normal ``-x``, deflects along its tangent ``(0, -1)`` by
        ``r d_theta - d_z = W (r K_z theta + K_theta theta) / D`` (:func:`radial_interval`'s
        ``e_t``): the general solve written out, a third of its operations.
        """
        _, _, _, k_zz, k_zt, k_tt = entries
        radius = contacts[0][0]
        return params["mass"] * GRAVITY * (radius * k_zt + k_tt) / (k_zz * k_tt - k_zt * k_zt)

    def clearance_interval(self, params: dict, entries, contacts, planned=(0.0, 0.0), xp=NUMPY):
        """Return the press magnitudes (N) whose insertion succeeds, and more.

        :func:`~visco_gym.tasks.common.survival_interval` of the whole displacement in the
        hand with the fixture's clearance, relative to ``planned`` ``(x, z)`` (m: the
        correction minus the drift): ``(low, high, d_g, d_1, holds)``. The direct form of the
        test; the environment scores the same test through :meth:`insertion_terms`.
        """
        return self._interval(params, entries, contacts, xp, planned, self.config["placement"])

    def _interval(self, params, entries, contacts, xp, planned, clearance):
        psi = params["axis"]
        return common.survival_interval(
            entries,
            contacts,
            (0.0, -params["mass"] * GRAVITY, 0.0),
            (xp.cos(psi), xp.sin(psi), 0.0),
            clearance["translation"],
            clearance["rotation"],
            xp,
            total=True,
            planned_x=planned[0],
            planned_z=planned[1],
            with_holds=True,
        )

    def insertion_terms(
        self, params: dict, index, t_n, t_t, grasp=None, xp=NUMPY
    ) -> TactileInsertion:
        """Return the terms of an insertion at ages ``t_n``, ``t_t`` (s) at grid angle ``index``.

        Broadcasts over the arguments and the episode's quantities (hidden ones included): one
        call evaluates a grid of plans over a set of materials. ``xp=SCALAR`` for one episode's
        floats (with its ``grasp``).
        """
        entries, contacts = grasp or self.grasp(params, index, 1.0, t_n, t_t, xp)
        radial = (contacts[0][0], contacts[1][2], contacts[1][3], contacts[0][4:], contacts[1][4:])
        return self._insertion(params, entries, radial, self.drift(params, contacts), xp)

    def _insertion(self, params: dict, entries, radial, drift, xp) -> TactileInsertion:
        """Return :meth:`insertion_terms` of a grasp's entries, fingertips and drift.

        ``radial``: the fingertips as :func:`radial_interval` takes them; what an insertion
        reads of a grasp, so that a batch picks no more.
        """
        # the contact conditions and the rotation; the translations are windows in the press
        psi = params["axis"]
        low, high, d_g, d_1, holds = radial_interval(
            entries,
            radial,
            params["mass"] * GRAVITY,
            (xp.cos(psi), xp.sin(psi)),
            self.config["placement"]["rotation"],
            xp,
        )
        press, spread = params["press"], self.config["insertion"]["spread"]
        return {
            "holds": holds,
            "f_low": xp.maximum(low / press, 1.0 - spread),
            "f_high": xp.minimum(high / press, 1.0),
            "x_0": drift + d_g[0],
            "z_0": d_g[1],
            "b_x": press * d_1[0],
            "b_z": press * d_1[1],
        }

    def admitted_fractions(self, terms: TactileInsertion, c_x, c_z) -> tuple:
        """Return the realized press fractions ``[low, high]`` whose insertion succeeds.

        Those the contact conditions and the rotation admit, within which each axis's
        displacement minus the correction stays inside the clearance: ``|a + b f| <= tol``.
        Empty when ``low > high``; the grasp must also hold (``terms["holds"]``).
        """
        tol = self.config["placement"]["translation"]
        if isinstance(terms["b_x"], float):  # one episode: plain floats
            low, high = terms["f_low"], terms["f_high"]
            for a, b in ((terms["x_0"] - c_x, terms["b_x"]), (terms["z_0"] - c_z, terms["b_z"])):
                if b == 0:
                    if abs(a) > tol:
                        return math.inf, -math.inf
                    continue
                f_1, f_2 = (-tol - a) / b, (tol - a) / b
                # the scalar backend's: the builtins' results, without their generic calls
                lo, hi = SCALAR.minimum(f_1, f_2), SCALAR.maximum(f_1, f_2)
                low, high = SCALAR.maximum(low, lo), SCALAR.minimum(high, hi)
            return low, high

        def window(a, b):  # the press fractions f with |a + b f| <= tol
            with np.errstate(divide="ignore", invalid="ignore"):
                f_1, f_2 = (-tol - a) / b, (tol - a) / b
            # b > 0: [f_1, f_2]; b < 0: [f_2, f_1] (-tol - a <= tol - a): the ordered pair
            low, high = np.minimum(f_1, f_2), np.maximum(f_1, f_2)
            if np.count_nonzero(b == 0):  # no press moves the displacement: all or none
                inside = np.abs(a) <= tol
                low = np.where(b == 0, np.where(inside, -np.inf, np.inf), low)
                high = np.where(b == 0, np.where(inside, np.inf, -np.inf), high)
            return low, high

        lx, hx = window(terms["x_0"] - c_x, terms["b_x"])
        lz, hz = window(terms["z_0"] - c_z, terms["b_z"])
        low = np.maximum(np.maximum(terms["f_low"], lx), lz)
        high = np.minimum(np.minimum(terms["f_high"], hx), hz)
        return low, high

    def success_probability(self, terms: TactileInsertion, c_x, c_z):
        """Return the probability over the realized press that the insertion succeeds."""
        low, high = self.admitted_fractions(terms, c_x, c_z)
        spread = self.config["insertion"]["spread"]
        return terms["holds"] * np.clip(high - low, 0.0, None) / spread

    def best_correction(self, terms: TactileInsertion) -> tuple:
        """Return the correction ``(c_x, c_z)`` that centres both clearances on the admitted press.

        Each axis's clearance admits a window of press fractions of fixed width, placed by the
        correction; centring both on the fractions the contact conditions and the rotation admit
        covers the most of them, exactly (the smaller window, or all of them). Clipped to the
        action range.
        """
        spread = self.config["insertion"]["spread"]
        f_low, f_high = terms["f_low"], terms["f_high"]
        f = np.where(f_low <= f_high, 0.5 * (f_low + f_high), 1.0 - 0.5 * spread)
        low, high = self.correction_bounds
        return (
            np.clip(terms["x_0"] + f * terms["b_x"], low, high),
            np.clip(terms["z_0"] + f * terms["b_z"], low, high),
        )

    def plan_terms(self, params: dict, index, preload, held=0.0) -> TactileInsertion:
        """Return the insertion terms of a plan (:meth:`insertion_terms` at its ages).

        The plan: at grid angle ``index``, lifted after ``preload`` (s), held ``held`` (s),
        inserted after the transport; the ages at the insertion ``t_t = held + T``,
        ``t_n = preload + t_t``. Broadcasts like :meth:`insertion_terms`.
        """
        t_t = held + params["transport"]
        return self.insertion_terms(params, index, preload + t_t, t_t)

    def plan_value(self, params: dict, index, preload, held=0.0, correction=None) -> np.ndarray:
        """Return the expected return of a plan over the realized press.

        The plan: at grid angle ``index`` (one regrasp at once if it is not the first grasp),
        lift after ``preload`` (s), hold ``held`` (s), insert with ``correction`` ``(c_x, c_z)``
        (None: the best). Broadcasts like :meth:`insertion_terms`.
        """
        cfg_r = self.config["reward"]
        terms = self.plan_terms(params, index, preload, held)
        c_x, c_z = self.best_correction(terms) if correction is None else correction
        moved = 1.0 * (np.asarray(index) != params["initial_index"])
        return (
            cfg_r["success"] * self.success_probability(terms, c_x, c_z)
            - cfg_r["time_cost"] * (preload + (held + params["transport"]))
            - cfg_r["regrasp_cost"] * moved
        )

    # --- one step -------------------------------------------------------------------------------
    def decide(self, params: dict, state: dict, unit_action, xp=NUMPY) -> dict:
        """Return what a decision does: keep, regrasp or lift; then hold or insert."""
        cfg_r = self.config["reward"]
        lifted, preload, held = state["lifted"], state["preload"], state["held"]
        index, move_left, target = state["theta_index"], state["move_left"], state["target_index"]
        free = 1.0 * (move_left <= 0)
        command = self.command_of(unit_action[0])
        wanted = self.theta_index_of(unit_action[1])
        preloading = 1.0 - lifted
        # half an interval short of the limit: the sums of intervals carry rounding
        forced = free * (preload >= (self.max_preload_steps - 0.5) * self.dt)
        go = 1.0 * (command == LIFT)
        choosing = preloading * free  # (each product once: the same numbers, fewer operations)
        lift = choosing * xp.maximum(go, forced)
        regrasp = choosing * (1.0 - lift) * (command == REGRASP) * (wanted != index)
        if self.move_steps <= 0:  # regrasp.duration 0: no regrasp (a factor 0, else 1, before)
            regrasp = 0.0 * regrasp
        wait = preloading - lift
        # (a flag into the maximum as it is: the same 0 or 1, one operation less)
        insert = lifted * xp.maximum(go, held >= (self.max_hold_steps - 0.5) * self.dt)
        hold = lifted - insert
        regrasping = regrasp > 0
        move_next = xp.where(regrasping, 1.0 * self.move_steps, move_left)
        move_next = xp.maximum(move_next - wait, 0.0)
        target_next = xp.where(regrasping, wanted, target)
        arrived = 1.0 * (move_next <= 0)
        low, high = self.correction_bounds
        new_state = dict(state)
        new_state.update(
            {
                "step": state["step"] + 1.0,
                "lifted": lifted + lift,
                "preload": preload + wait * self.dt,
                "held": held + hold * self.dt,
                "theta_index": xp.where(arrived > 0, target_next, index),
                "move_left": move_next,
                "target_index": target_next,
            }
        )
        return {
            "state": new_state,
            "wait": wait,
            "regrasp": regrasp,
            "lift": lift,
            "hold": hold,
            "insert": insert,
            "arrived": arrived,
            "correction_x": common.from_unit(unit_action[2], (low, high)),
            "correction_z": common.from_unit(unit_action[3], (low, high)),
            "time_cost": cfg_r["time_cost"]
            * ((wait + hold) * self.dt + insert * params["transport"]),
            "regrasp_cost": cfg_r["regrasp_cost"] * regrasp,
        }

    def measure(self, params: dict, decision: dict, xp=NUMPY) -> dict:
        """Return the reading at the decision's end, the grasp's metrics and the insertion."""
        state = decision["state"]
        insert, arrived = decision["insert"], decision["arrived"]
        lifted = state["lifted"]
        t_t = lifted * state["held"] + insert * params["transport"]
        t = state["preload"] + t_t  # since the close
        sliding = 1.0 - arrived
        fraction = 1.0 + sliding * self._hold_excess
        cbrt_fraction = None if xp is SCALAR else np.where(sliding > 0, self._hold_cbrt, 1.0)
        entries, contacts = self.grasp(
            params, state["theta_index"], fraction, t, t_t, xp, cbrt_fraction=cbrt_fraction
        )
        pad_1 = contacts[0]
        a, k_n, k_t, force_1 = pad_1[9], pad_1[4], pad_1[5], pad_1[7]
        g1, g2, g3 = planar_metrics(entries, xp=xp)
        if xp is SCALAR:  # one episode: no solve before the lift
            shear = self.pad_shear(params, entries, contacts, xp) if lifted else 0.0
        else:
            shear = lifted * self.pad_shear(params, entries, contacts, xp)
        true = [force_1 / k_n, a, shear, force_1]
        reading = self.sensor.read(true, params, state["step"], xp)
        drift = self.drift(params, contacts)
        outcome = self._insertion_outcome(params, decision, entries, contacts, drift, xp)
        return {
            "G1": g1,
            "G2": g2,
            "G3": g3,
            "K_n": k_n,
            "K_t": k_t,
            "contact_radius": a,
            "drift": drift,
            "reading": reading,
            "time": t,
            **outcome,
        }

    def _insertion_outcome(self, params: dict, decision: dict, entries, contacts, drift, xp):
        """Return the insertion's outcome where ``decision`` inserts, its fill elsewhere.

        ``entries``, ``contacts``: the grasp at the reading after the decision, which is the
        insertion's; ``drift`` the object's drift toward fingertip 1 (m). The insertion test
        runs only for the inserting environments of a batch
        (:func:`~visco_gym.tasks.common.where_needed`).
        """
        pad_1 = contacts[0]

        def play(pick):
            p = {key: pick(params[key]) for key in INSERTION_PARAMS}
            radial = (pad_1[0], contacts[1][2], contacts[1][3], pad_1[4:], contacts[1][4:])
            terms = self._insertion(p, pick(entries), pick(radial), pick(drift), xp)
            c_x, c_z = pick(decision["correction_x"]), pick(decision["correction_z"])
            low, high = self.admitted_fractions(terms, c_x, c_z)
            f = p["press_fraction"]
            spread = self.config["insertion"]["spread"]
            return {
                "inserted": terms["holds"] * (f >= low) * (f <= high),
                "dropped": 1.0 - terms["holds"],
                "sag": -terms["z_0"],
                # the realized press fraction and those the insertion admits
                "press_fraction": f,
                "insertion_low": low,
                "insertion_high": high,
                # the expectation over the realized press for the true material (a training
                # signal and a low-variance score; the reward uses the realized press)
                "expected_success": self.config["reward"]["success"]
                * terms["holds"]
                * xp.maximum(high - low, 0.0)
                / spread,
            }

        fill = {
            "inserted": 0.0,
            "dropped": 0.0,
            "sag": 0.0,
            "press_fraction": 0.0,
            "insertion_low": 0.0,
            "insertion_high": 0.0,
            "expected_success": 0.0,
        }
        return common.where_needed(decision["insert"], play, fill, xp)

    def score(self, params: dict, decision: dict, measured: dict, xp=NUMPY) -> StepResult:
        """Return the decision's reward terms; the new reading joins the history."""
        state = decision["state"]
        insert = decision["insert"]
        info = self.sensor.record(state, measured, xp)
        inserted = insert * measured["inserted"]
        success = self.config["reward"]["success"] * inserted
        reward = success - decision["time_cost"] - decision["regrasp_cost"]
        t_t = state["lifted"] * state["held"] + insert * params["transport"]
        t_n = state["preload"] + t_t
        low, high = self.config["theta"]["range"]
        info.update(
            {
                "success": success,
                "time_cost": decision["time_cost"],
                "regrasp_cost": decision["regrasp_cost"],
                "reward": reward,
                "survived": inserted,
                "dropped": insert * measured["dropped"],
                "lifted": state["lifted"],
                "regrasped": decision["regrasp"],
                "theta": low + state["theta_index"] * (high - low) / (len(self.thetas) - 1),
                "t_n": t_n,
                "t_t": t_t,
                "t_m": t_t,
                "time_used": t_n,
                "preload": state["preload"],
                "held": state["held"],
                "correction_x": insert * decision["correction_x"],
                "correction_z": insert * decision["correction_z"],
            }
        )
        terminated = insert
        if xp is SCALAR:
            terminated = bool(terminated)
            for key in ("survived", "dropped", "lifted", "regrasped"):
                info[key] = bool(info[key])
        return state, reward, terminated, False, info

    # --- physics for the simulated pads ---------------------------------------------------------
    def contact_law(self, params: dict):
        """Return the pads' law ``(forces, t_n, t_t) -> (K_n, K_t, K_m)`` of an episode.

        ``forces[..., 0]`` is fingertip 1's (hidden material), the rest elastic fingertips 2-3.
        """

        def law(forces, t_n, t_t):
            forces = np.asarray(forces, dtype=float)
            _, *k_1 = self.pad(params, forces[..., :1], t_n, t_t, NUMPY)
            _, *k_2 = self.elastic_pad(params, forces[..., 1:], NUMPY)
            return common.fingertip_columns(k_1, k_2, forces)

        return law


SPEC = TaskSpec(
    name="tactile_regrasp",
    title="TactileRegrasp",
    task=TactileRegraspTask,
    module="visco_gym",
    scene="visco_gym.sim.tactile_regrasp_scene:TactileRegraspScene",
    frame="visco_gym.envs.schematic:tactile_regrasp_schematic",
    reference="visco_gym.policies.tactile_regrasp:clairvoyant",
    baselines="visco_gym.policies.tactile_regrasp:baselines",
    references="visco_gym.policies.tactile_regrasp:references",
    best_heuristic="never-regrasp",
    episode_keys=("theta", "preload", "correction_x", "correction_z", "survived"),
    training_rewards={
        "expected": "visco_gym.wrappers:ExpectedSuccess",
        "shaped": "visco_gym.wrappers:ShapedInsertion",
    },
    teacher="visco_gym.policies.tactile_regrasp:teacher",
    evaluation_episodes=500,
    description="""
Three fingertips hold a sphere (paper §III-C); fingertip 1's pad material is hidden (stiffness
and creep time scale drawn per episode) and read by touch; fingertips 2-3 are elastic. The
hand closed wherever the object could be reached; as fingertip 1 creeps the object drifts in the
hand. The robot keeps, regrasps to a grid angle or lifts, then inserts the object into a fixture
with a known press force, correcting the predicted displacement in the hand. Config:
``configs/envs/tactile_regrasp.yaml``; docs/envs.md.
""",
    observation="""
``Box(-1, 1, (5 + 5 k + 8,), float32)`` (k = ``sensor.history``, 4: 33 entries): decisions
taken, lifted, current angle, remaining move, target angle; the last k readings of fingertip
1, newest first, each ``(indentation, radius, shear, force, time)`` over the sensor's full scale
(-1 where no reading yet); then F, sphere radius, mass, friction, press force, press axis,
transport time and the first grasp angle. The pad's material is never observed.
""",
    action="""
``Box(-1, 1, (4,), float32)``: ``(command, angle, correction_x, correction_z)``. Before the lift
command < -1/3 keeps, in [-1/3, 1/3] regrasps to the grid angle nearest ``angle``, > 1/3 lifts;
once lifted command > 1/3 inserts with the correction (mapped onto ``action.correction``),
otherwise holds one interval.
""",
    rewards="""
``success - time_cost - regrasp_cost``: ``w_s`` for an insertion within the clearance, ``c_t``
per second of preload, hold and transport, ``c_r`` per regrasp; every term in ``info``, and at
the insertion ``expected_success``, the success's expectation over the realized press for the
episode's material (training reward ``"expected"``).
""",
    episode_end="""
Terminates at the insertion. Never truncated: the lift and the insertion are forced after
``timing.max_preload`` (once a move has ended) and ``timing.max_hold``.
""",
    version_history="v0: initial version (visco-gym 0.4); the PyBullet id since visco-gym 0.9.",
)
