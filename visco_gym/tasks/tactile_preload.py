"""The Tactile Preload task: feel the pads creep, then lift, compensate and place in time.

A two-finger gripper grasps an object with flat-ish sides, as in the Preload task, but the
pads' material is hidden: each episode draws a stiffness scale and a creep time scale
(:mod:`visco_gym.tasks.tactile`). The robot carries the object a distance ``D`` and places it
into a fixture whose clearance bounds the object's displacement in the hand.

Timeline, one decision per control interval Δ (a lift takes no time):

1. **close** (the first step) at the offset ``X`` and grasp force ``F_n`` of the action, the
   object supported: normal load only; the pads read the first contact (t = 0);
2. **preload**: at each decision wait one interval (the contact creeps and grows, Eqs. 14,
   19-20; a new reading comes) or **lift**: the weight loads the pads tangentially and they
   read the object's shear displacement (its sag in the hand). The lift is forced once the
   preload reaches ``timing.max_preload``;
3. **lifted**: hold one more interval (the sag creeps; a new reading) or **carry** to the
   fixture in the action's transport time ``T``, the fixture pose lowered by the action's
   correction ``c`` (the sag the robot predicts at the placement). The carry is forced after
   ``timing.max_hold``;
4. the **placement**, ``T`` after the carry starts, with contact ages ``t_n = t_p + t_h + T``,
   ``t_t = t_h + T`` (``t_h`` the lifted hold): the motion's deceleration loads the object with
   ``P = f m a_peak`` in the direction ``transport.direction`` (``a_peak = 5.77 D / T^2``, the
   peak of a minimum-jerk move; the realized fraction ``f`` is uniform on
   ``[1 - transport.spread, 1]``). The placement succeeds when the grasp holds (no
   separation, no slip) and the object's whole displacement in the hand, its sag under the
   weight and the load's deflection, minus the correction, stays within the fixture's
   clearance (``placement.translation`` per axis, ``placement.rotation``):
   :func:`~visco_gym.tasks.common.survival_interval` with ``total=True``.

Why touch pays: the sag at the placement is the weight over the pads' tangential stiffness
after ``t_h + T`` of creep (``K_t ~ s^(2/3) g(t_t / gamma) / sqrt(g(t_n / gamma))``); over the
prior it spans several clearances, so a blind robot cannot compensate it. Touch measures it:
the indentation ``F / K_n(t)`` and the contact radius ``a(t)`` give the stiffness scale from
their ratio at once and the time scale from how fast they grow, and the model predicts the
creep over the transport from them. A slow transport loads the grasp little but lets the sag
creep; a fast one loads it hard; a longer preload grows the contact but costs time: where the
balance lies depends on the same two hidden numbers.

Reward: ``-c_c max(0, F_n / F_crush - 1)^2`` at the close, ``-c_t Δ`` per wait or hold, and at
the carry ``-c_t T + w_s * placed``.
"""

from __future__ import annotations

import math
from typing import TypedDict

import numpy as np
from gymnasium import spaces

from ..constants import GRAVITY
from ..model.backend import NUMPY, SCALAR
from ..model.grasp import planar_metrics
from . import common, tactile
from .base import StepResult, Task, TaskSpec, episodes_ahead_of
from .config import Param
from .rng import stream_key

MINIMUM_JERK_PEAK = 10.0 / math.sqrt(3.0)  # peak acceleration of a rest-to-rest move, x D / T^2

SCHEMA = {
    "material": common.material_param(
        "nominal pad material (preset, moduli or YAML file; a list: drawn per episode)"
    ),
    "creep": common.CREEP,
    "fingertip_radius": common.FINGERTIP_RADIUS,
    "hidden": tactile.hidden_material_schema(),
    "object": common.two_finger_object_schema(),
    "transport": {
        "distance": Param(
            "range", [0.2, 0.6], "distance D carried to the fixture", "m", 1e-3, 100.0
        ),
        "direction": Param(
            "range",
            [-2.356, -0.785],
            "direction of the placement's inertial load in the grasp plane (-pi/2: down)",
            "rad",
            -math.pi,
            math.pi,
        ),
        "spread": Param(
            "float",
            0.5,
            "the realized load is uniform on [(1 - spread), 1] times the planned peak",
            "",
            0.0,
            1.0,
        ),
    },
    "placement": {
        "translation": Param(
            "float",
            2e-4,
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
        "transport_time": Param(
            "range", [0.3, 3.0], "transport time T of the move to the fixture", "s", 1e-3, 1e3
        ),
        "correction": Param(
            "range",
            [0.0, 0.003],
            "placement correction c: the fixture pose lowered by the predicted sag",
            "m",
            -1.0,
            1.0,
        ),
        "offset": Param(
            "range", [-0.02, 0.02], "contact offset X from the centre of mass", "m", -1.0, 1.0
        ),
        "force": Param("range", [1.0, 15.0], "grasp force F_n per finger", "N", 1e-3, 1e4),
    },
    "timing": {
        "control_interval": Param(
            "float", 0.25, "time between decisions (and readings), Δ", "s", 1e-3, 100.0
        ),
        "max_preload": Param("float", 10.0, "the lift is forced after this preload", "s", 0.0, 1e4),
        "max_hold": Param(
            "float", 2.0, "the carry is forced after this hold in the air", "s", 0.0, 1e4
        ),
        **common.simulation_timing_schema(),
    },
    "reward": {
        "success": Param("float", 1.0, "w_s, reward of a successful placement", "", 0.0, 1e3),
        "time_cost": Param(
            "float",
            0.05,
            "c_t, cost per second of the cycle (preload and transport)",
            "1/s",
            0.0,
            1e3,
        ),
        "crush_cost": Param(
            "float", 20.0, "c_c, cost of (F_n / F_crush - 1)^2 beyond the limit", "", 0.0, 1e6
        ),
    },
}

# Observed episode quantities, in observation order: (name, config path, log-scaled).
OBSERVED = (
    ("half_width", ("object", "half_width"), False),
    ("mass", ("object", "mass"), False),
    ("friction", ("object", "friction"), False),
    ("curvature", ("object", "curvature"), False),
    ("crush_force", ("object", "crush_force"), False),
    ("distance", ("transport", "distance"), False),
    ("direction", ("transport", "direction"), False),
)
HIDDEN = (
    ("stiffness_scale", ("hidden", "stiffness_scale"), True),
    ("time_scale", ("hidden", "time_scale"), True),
)
# observed, hidden, then the realized load fraction and the sensor-noise stream's key
RANDOM_SLOTS = len(OBSERVED) + len(HIDDEN) + 2
ACTIONS = ("command", "transport_time", "correction", "offset", "force")
# what a placement reads of an episode, its pads given (TactilePreloadTask.placement)
PLACEMENT_PARAMS = ("half_width", "mass", "friction", "direction", "distance", "load_fraction")


class TactilePreloadParams(TypedDict):
    """One episode's drawn quantities (floats, or arrays over a batch); SI units."""

    half_width: float  # m
    mass: float  # kg
    friction: float
    curvature: float  # 1/m
    crush_force: float  # N
    distance: float  # m, carried to the fixture
    direction: float  # rad, of the placement's inertial load
    stiffness_scale: float  # hidden: moduli relative to the material's
    time_scale: float  # hidden: gamma, relaxation times relative to the material's
    load_fraction: float  # realized load / planned peak
    noise_key: float  # the sensor noise stream (an integer below 2**53)


class TactilePreloadDecision(TypedDict):
    """What one decision did (:meth:`TactilePreloadTask.decide`)."""

    state: dict  # after the decision (its history is filled in by score)
    close: float  # 1.0 at the first step
    wait: float  # 1.0 where the preload goes on one interval
    lift: float  # 1.0 where the object is lifted
    hold: float  # 1.0 where the lifted object is held one interval
    carry: float  # 1.0 where the object is carried and placed
    preload: float  # s, from the close to the lift (so far, before it)
    held: float  # s, lifted so far
    transport_time: float  # s
    correction: float  # m
    offset: float  # m
    force: float  # N
    time_cost: float
    crush_cost: float


class TactilePreloadTask(tactile.Sensed, Task):
    """Definition of the Tactile Preload task (hidden pads, touch, lift and placement)."""

    name = "tactile_preload"
    schema = SCHEMA
    random_slots = RANDOM_SLOTS
    batch_starts = True  # its batch draw is one episode's, bitwise (test_analytic_envs)

    def __init__(self, config=None, **overrides):
        super().__init__(config, **overrides)
        cfg = self.config
        self.creep = cfg["creep"]
        self.dt = cfg["timing"]["control_interval"]
        self.max_preload_steps = math.floor(cfg["timing"]["max_preload"] / self.dt + 1e-9)
        self.max_hold_steps = math.floor(cfg["timing"]["max_hold"] / self.dt + 1e-9)
        # the close, the waits, the lift, the holds, the carry
        self.horizon = self.max_preload_steps + self.max_hold_steps + 3
        self.history = cfg["sensor"]["history"]
        self.observed = common.resolve_observed(cfg, OBSERVED)
        self.hidden = common.resolve_observed(cfg, HIDDEN)
        self.action_bounds = {name: cfg["action"][name] for name in ACTIONS[1:]}
        common.check_side_curvature(cfg)
        t_high = cfg["action"]["transport_time"][1]
        self.time_span = (self.max_preload_steps + self.max_hold_steps) * self.dt + t_high
        self.sensor = tactile.Sensor(
            cfg["sensor"],
            tactile.full_scale(self.materials, self._largest_readings_of),
            self.time_span,
            self.dt,
        )
        self.scales = self.sensor.scales
        n_obs = 2 + len(tactile.READING_FIELDS) * self.history + len(OBSERVED)
        self.observation_space = spaces.Box(-1.0, 1.0, (n_obs,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (len(ACTIONS),), np.float32)
        self.reference = (1.0, 1.0, 1.0)  # no metric term: the metrics are reported, not scored

    def _largest_readings_of(self, m) -> dict:
        """Largest noiseless readings of material ``m`` the config admits (see full_scale)."""
        cfg = self.config
        s_low = cfg["hidden"]["stiffness_scale"][0]
        c_low, c_high = cfg["object"]["curvature"]
        f_low, f_high = cfg["action"]["force"]
        r_f = cfg["fingertip_radius"]
        g_min = m.equilibrium_ratio(self.creep)
        flattest, roundest = 1.0 / (1.0 / r_f + c_low), 1.0 / (1.0 / r_f + c_high)
        a, *_ = tactile.pad_contact(m, self.creep, f_high, flattest, g_min, 1.0, s_low)
        _, k_n, *_ = tactile.pad_contact(m, self.creep, f_high, roundest, g_min, 1.0, s_low)
        # the shear creeps through the hold and the transport: K_t ~ a(t_n) g(t_t), least
        # where both ages are long (sqrt(g_min) g_min / g_min ... at t_n = t_t)
        _, _, k_t, _ = tactile.pad_contact(m, self.creep, f_low, roundest, g_min, g_min, s_low)
        weight = cfg["object"]["mass"][1] * GRAVITY
        return {
            "indentation": float(f_high / k_n),
            "radius": float(a),
            "shear": float(weight / (2.0 * k_t)),
            "force": float(f_high),
        }

    # --- episodes -------------------------------------------------------------------------------
    def sample(self, u) -> TactilePreloadParams:
        """Draw an episode from ``RANDOM_SLOTS`` uniforms (floats, or arrays)."""
        n_obs, n_hid = len(OBSERVED), len(HIDDEN)
        params = common.draw_observed(self.observed, u)
        params.update(common.draw_observed(self.hidden, u[n_obs : n_obs + n_hid]))
        spread = self.config["transport"]["spread"]
        params["load_fraction"] = 1.0 - spread * u[n_obs + n_hid]
        params["noise_key"] = 1.0 * stream_key(u[n_obs + n_hid + 1])
        self.draw_material(params, u)
        return params

    def initial_state(self, params: dict, xp=NUMPY) -> dict:
        """Return the start: not closed, not lifted, no readings."""
        zero = 0.0 * params["mass"]
        return {
            "step": zero,
            "lifted": zero,
            "preload": zero,
            "held": zero,
            "offset": zero,
            "force": zero,
            **self.sensor.empty(zero),
        }

    def observe_state(self, state: dict, xp=NUMPY) -> list:
        """Return the progress entries: decisions taken, lifted, then the reading history."""
        return [
            2.0 * state["step"] / self.horizon - 1.0,
            2.0 * state["lifted"] - 1.0,
            *self.sensor.observe(state, xp),
        ]

    def observe_episode(self, params: dict, xp=NUMPY) -> list:
        """Return the normalized observed quantities (the hidden material is not among them)."""
        return common.observe_quantities(self.observed, params, xp)

    def decode_progress(self, observation) -> tuple[int, bool]:
        """Return ``(decisions taken, lifted)`` from an observation."""
        step = round((float(observation[0]) + 1.0) / 2.0 * self.horizon)
        return step, bool(observation[1] > 0)

    def decode_readings(self, observation) -> list:
        """Return the physical readings in an observation, newest first.

        Readings before the carry come at whole control intervals after the close: times
        within the float32 observation's precision (~1e-7 of the span) of that grid are
        snapped to it. The reading after the carry (at ``t_p + t_h + T``) keeps its time.
        """
        readings = self.sensor.decode(observation, 2)
        for reading in readings:
            snapped = round(reading["time"] / self.dt) * self.dt
            if abs(snapped - reading["time"]) <= 1e-6 * (self.time_span + self.dt):
                reading["time"] = snapped
        return readings

    def episodes_ahead(self, num_envs: int) -> int:
        """Return the episodes per environment an environment draws ahead.

        About 3072 in all, between 2 and 64 each (a single environment's blocks as by default):
        its draw is cheap to start (~0.1 ms) and its batch's temporaries are what cost, so
        smaller, more frequent draws pay. Measured against the default's 4 (in one process,
        alternated chunks of 50 steps, the same episodes): x1.04-1.06 at x1024 (3 each),
        x1.08 at x2048 (2 each); Tactile Regrasp, whose draw costs ~0.35 ms to start, loses
        2-5 % so (it keeps the default).
        """
        if num_envs == 1:  # a single environment's blocks: the default's
            return super().episodes_ahead(num_envs)
        return episodes_ahead_of(num_envs, in_all=3072, least=2)

    # --- one step -------------------------------------------------------------------------------
    def decide(self, params: dict, state: dict, unit_action, xp=NUMPY) -> TactilePreloadDecision:
        """Return what a decision does: close, wait or lift, hold or carry."""
        cfg_r = self.config["reward"]
        bounds = self.action_bounds
        k, lifted = state["step"], state["lifted"]
        closing = k == 0
        close = 1.0 * closing
        go = 1.0 * (unit_action[0] >= 0.0)
        offset = xp.where(
            closing, common.from_unit(unit_action[3], bounds["offset"]), state["offset"]
        )
        force = xp.where(closing, common.from_unit(unit_action[4], bounds["force"]), state["force"])
        preload, held = state["preload"], state["held"]
        preloading = (1.0 - close) * (1.0 - lifted)
        # half an interval short of the limit: the sums of intervals carry rounding
        # (a flag into the maximum as it is: the same 0 or 1, one operation less)
        lift = preloading * xp.maximum(go, preload >= (self.max_preload_steps - 0.5) * self.dt)
        wait = preloading - lift
        carry = lifted * xp.maximum(go, held >= (self.max_hold_steps - 0.5) * self.dt)
        hold = lifted - carry
        transport_time = common.from_unit(unit_action[1], bounds["transport_time"])
        correction = common.from_unit(unit_action[2], bounds["correction"])
        dt = self.dt
        preload, held = preload + wait * dt, held + hold * dt  # after the decision
        new_state = dict(state)
        new_state.update(
            {
                "step": k + 1.0,
                "lifted": lifted + lift,
                "preload": preload,
                "held": held,
                "offset": offset,
                "force": force,
            }
        )
        return {
            "state": new_state,
            "close": close,
            "wait": wait,
            "lift": lift,
            "hold": hold,
            "carry": carry,
            "preload": preload,
            "held": held,
            "transport_time": transport_time,
            "correction": correction,
            "offset": offset,
            "force": force,
            "time_cost": cfg_r["time_cost"] * ((wait + hold) * dt + carry * transport_time),
            "crush_cost": close * self.crush_cost(params, force, xp),
        }

    def effective_radius(self, params: dict):
        """Return the pads' effective radius on the object's sides, ``1/(1/R_f + 1/R_b)`` (m)."""
        return 1.0 / (1.0 / self.config["fingertip_radius"] + params["curvature"])

    def pad(self, params: dict, force, t_n, t_t, xp=NUMPY):
        """Return ``(a, K_n, K_t, K_m)`` of a pad at ages ``t_n``, ``t_t`` (s) of the episode."""
        return self.hidden_pad(params, force, t_n, t_t, self.effective_radius(params), xp)

    def grasp(self, params: dict, offset, force, t_n, t_t, xp=NUMPY):
        """Return the planar entries and contacts of the two-finger grasp at the ages."""
        a, k_n, k_t, k_m = self.pad(params, force, t_n, t_t, xp)
        w, mu = params["half_width"], params["friction"]
        contacts = common.two_finger_contacts(w, offset, k_n, k_t, k_m, force, mu, a)
        return common.mirror_pads_entries(w, offset, k_n, k_t, k_m), contacts

    def peak_load(self, params: dict, transport_time):
        """Return the planned peak inertial load of the transport, ``m 5.77 D / T^2`` (N)."""
        return params["mass"] * MINIMUM_JERK_PEAK * params["distance"] / transport_time**2

    def placement(
        self,
        params: dict,
        offset,
        force,
        t_n,
        t_t,
        transport_time,
        correction=None,
        xp=NUMPY,
        grasp=None,
    ) -> dict:
        """Return the placement's survived load interval and whether the grasp holds the weight.

        ``t_n``, ``t_t``: the contact ages at the placement (s); ``correction``: how far the
        fixture pose is lowered (m), None for the best one (:meth:`best_correction`). Returns
        ``{"placement_low", "placement_high", "holds", "sag", "correction"}``: the loads (N)
        whose placement succeeds, 1.0 where the grasp carries the weight without slip or
        separation, the sag under the weight (m, downward positive) and the correction used.
        ``grasp``: the :meth:`grasp` at these ages if already known, or its pads'
        ``(K_n, K_t, K_m, a)`` alone (all the placement reads of the grasp, see
        :func:`~visco_gym.tasks.common.mirror_pads_interval`).
        """
        if grasp is None:
            a, k_n, k_t, k_m = self.pad(params, force, t_n, t_t, xp)
        elif len(grasp) == 2:  # (entries, contacts)
            k_n, k_t, k_m, _, _, a = grasp[1][0][4:10]
        else:
            k_n, k_t, k_m, a = grasp
        psi = params["direction"]
        pad = (k_n, k_t, k_m, force, params["friction"], a)
        weight = params["mass"] * GRAVITY
        tol = self.config["placement"]

        def interval(planned_z, tol_z=None, with_holds=False):
            return common.mirror_pads_interval(
                pad,
                params["half_width"],
                offset,
                weight,
                (xp.cos(psi), xp.sin(psi)),
                tol["translation"],
                tol["rotation"],
                xp,
                planned_z=planned_z,
                tol_z=tol_z,
                with_holds=with_holds,
            )

        if correction is None:
            correction = self.best_correction(params, transport_time, interval(0.0, math.inf))
        low, high, d_g, _, holds = interval(-correction, with_holds=True)
        return {
            "placement_low": low,
            "placement_high": high,
            "holds": holds,
            "sag": -d_g[1],
            "correction": correction,
        }

    def best_correction(self, params: dict, transport_time, unbounded) -> np.ndarray:
        """Return the correction that centres the clearance on the loads that can succeed.

        ``unbounded`` is the survival interval without the vertical clearance, with the
        displacements ``d_g``, ``d_1``. The vertical clearance admits a window of loads of fixed
        width whose place the correction sets; centring it on the realizable loads that the
        other conditions admit maximizes the share inside, exactly. Clipped to the action range.
        """
        low, high, d_g, d_1 = unbounded
        p_max = self.peak_load(params, transport_time)
        spread = self.config["transport"]["spread"]
        lo = np.maximum(low, (1.0 - spread) * p_max)
        hi = np.minimum(high, p_max)
        empty = lo > hi
        centre = np.where(empty, (1.0 - 0.5 * spread) * p_max, 0.5 * (lo + hi))
        c_low, c_high = self.action_bounds["correction"]
        return np.clip(-(d_g[1] + centre * d_1[1]), c_low, c_high)

    def measure(self, params: dict, decision: dict, xp=NUMPY) -> dict:
        """Return the reading at the decision's end, the grasp's metrics and the placement.

        A reading comes at the close (t = 0), after each wait, at the lift (the freshly loaded
        contact's sag, t_t = 0+), after each hold, and after the carry (the static sag at the
        placement, the fixture's load gone).
        """
        carry = decision["carry"]
        t_p, t_h = decision["preload"], decision["held"]
        lifted = decision["state"]["lifted"]
        t_t = lifted * t_h + carry * decision["transport_time"]
        t = t_p + t_t  # since the close
        force, offset = decision["force"], decision["offset"]
        entries, contacts = self.grasp(params, offset, force, t, t_t, xp)
        k_n, k_t, k_m, _, _, a = contacts[0][4:10]
        g1, g2, g3 = planar_metrics(entries, xp=xp)
        indentation = force / k_n
        shear = lifted * params["mass"] * GRAVITY / (2.0 * k_t)
        true = [indentation, indentation, a, a, shear, shear, force, force]  # READING_FIELDS
        reading = self.sensor.read(true, params, decision["state"]["step"] - 1.0, xp)
        outcome = self._placement_outcome(params, decision, (k_n, k_t, k_m, a), xp)
        return {
            "G1": g1,
            "G2": g2,
            "G3": g3,
            "K_n": k_n,
            "K_t": k_t,
            "contact_radius": a,
            "reading": reading,
            "time": t,
            **outcome,
        }

    def _placement_outcome(self, params: dict, decision: dict, pads: tuple, xp=NUMPY) -> dict:
        """Return the placement's outcome where ``decision`` carries, its fill elsewhere.

        ``pads``: the pads' ``(K_n, K_t, K_m, a)`` at the reading after the decision, which
        are the placement's (its ages are the reading's). The :meth:`placement` test runs only
        for the carrying environments of a batch (:func:`~visco_gym.tasks.common.where_needed`).
        """
        k_n, k_t, k_m, a = pads
        offset, force = decision["offset"], decision["force"]
        spread = self.config["transport"]["spread"]
        success = self.config["reward"]["success"]

        def play(pick):
            p = {key: pick(params[key]) for key in PLACEMENT_PARAMS}
            transport = pick(decision["transport_time"])
            test = self.placement(
                p,
                pick(offset),
                pick(force),
                None,  # the ages are the reading's: its pads are the placement's
                None,
                transport,
                pick(decision["correction"]),
                xp,
                (pick(k_n), pick(k_t), pick(k_m), pick(a)),
            )
            peak = self.peak_load(p, transport)
            load = p["load_fraction"] * peak
            low, high = test["placement_low"], test["placement_high"]
            inside = 1.0 * (load >= low) * (load <= high)
            # the share of the realized loads, uniform on [(1 - spread) P, P], inside [low, high]
            chance = common.survival_probability(low, high, peak, spread, xp)
            return {
                "placed": test["holds"] * inside,
                # the expectation over the realized load for the true material (a training
                # signal and a low-variance score; the reward uses the realized load)
                "expected_success": success * test["holds"] * chance,
                "dropped": 1.0 - test["holds"],
                "load": load,
                "placement_low": test["placement_low"],
                "placement_high": test["placement_high"],
                "sag": test["sag"],
            }

        fill = {
            "placed": 0.0,
            "expected_success": 0.0,
            "dropped": 0.0,
            "load": 0.0,
            "placement_low": 0.0,
            "placement_high": 0.0,
            "sag": 0.0,
        }
        return common.where_needed(decision["carry"], play, fill, xp)

    def score(self, params: dict, decision: dict, measured: dict, xp=NUMPY) -> StepResult:
        """Return the decision's reward terms; the new reading joins the history."""
        carry = decision["carry"]
        state = decision["state"]
        info = self.sensor.record(state, measured, xp)
        placed = carry * measured["placed"]
        success = self.config["reward"]["success"] * placed
        reward = success - decision["time_cost"] - decision["crush_cost"]
        t_p, t_h = decision["preload"], decision["held"]
        t_tr = carry * decision["transport_time"]
        t_n = t_p + t_h + t_tr
        t_t = state["lifted"] * (t_h + t_tr)
        info.update(
            {
                "success": success,
                "time_cost": decision["time_cost"],
                "crush_cost": decision["crush_cost"],
                "reward": reward,
                "survived": placed,
                "dropped": carry * measured["dropped"],
                "lifted": state["lifted"],
                "t_n": t_n,
                "t_t": t_t,
                "t_m": t_t,  # the torsion ages with the tangential load
                "time_used": t_n,
                "preload": t_p,
                "held": t_h,
                "transport_time": t_tr,
                "correction": carry * decision["correction"],
                "offset": decision["offset"],
                "force": decision["force"],
            }
        )
        terminated = carry
        if xp is SCALAR:
            terminated = bool(terminated)
            for key in ("survived", "dropped", "lifted"):
                info[key] = bool(info[key])
        return state, reward, terminated, False, info

    # --- physics for the references and the simulated pads -----------------------------------
    def plan_value(
        self, params: dict, offset, force, preload, transport_time, correction=None, held=0.0
    ) -> np.ndarray:
        """Return a plan's expected return: close, wait ``t_p``, lift, hold ``t_h``, carry.

        The close at ``(X, F_n)``, the carry in ``T`` with the correction ``c`` (None: the
        best, :meth:`best_correction`). The expectation is over the realized load fraction;
        the arguments and the episode's quantities (hidden ones included) broadcast, so one
        call evaluates a grid of plans over a set of materials.
        """
        cfg_r = self.config["reward"]
        t_t = held + transport_time
        test = self.placement(
            params, offset, force, preload + t_t, t_t, transport_time, correction, NUMPY
        )
        p_max = self.peak_load(params, transport_time)
        spread = self.config["transport"]["spread"]
        low, high = test["placement_low"], test["placement_high"]
        if spread == 0:  # the load is the planned peak
            prob = 1.0 * (low <= p_max) * (high >= p_max)
        else:  # the share of [(1 - spread) P, P] inside [low, high]
            covered = np.minimum(high, p_max) - np.maximum(low, (1.0 - spread) * p_max)
            prob = np.maximum(covered, 0.0) / (spread * p_max)
        return (
            cfg_r["success"] * test["holds"] * prob
            - cfg_r["time_cost"] * (preload + held + transport_time)
            - self.crush_cost(params, force, NUMPY)
        )

    def crush_cost(self, params: dict, force, xp=NUMPY):
        """Return the cost of a grasp force beyond the object's, ``c_c max(0, F/F_crush - 1)^2``."""
        excess = xp.maximum(force / params["crush_force"] - 1.0, 0.0)
        return self.config["reward"]["crush_cost"] * excess * excess

    def contact_law(self, params: dict):
        """Return the pads' law ``(forces, t_n, t_t) -> (K_n, K_t, K_m)`` of an episode."""

        def law(forces, t_n, t_t):
            _, k_n, k_t, k_m = self.pad(params, forces, t_n, t_t, NUMPY)
            return k_n, k_t, k_m

        return law

    def unit_action(
        self, command: float, transport_time=None, correction=None, offset=None, force=None
    ) -> np.ndarray:
        """Return the action in [-1, 1]^5 of a physical decision (None: the range's middle).

        A value beyond its range (``action.<name>``) maps to the range's end, as the
        environment clips an action; a value that is not a finite number is a ``ValueError``.
        """
        physical = (transport_time, correction, offset, force)
        for name, value in zip(ACTIONS, (command, *physical), strict=True):
            if value is not None and not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number, got {value!r}")
        values = []
        for name, value in zip(ACTIONS[1:], physical, strict=True):
            bounds = self.action_bounds[name]
            values.append(0.0 if value is None else common.to_unit(value, bounds, xp=SCALAR))
        return np.clip(np.array([command, *values], dtype=np.float32), -1.0, 1.0)


SPEC = TaskSpec(
    name="tactile_preload",
    title="TactilePreload",
    task=TactilePreloadTask,
    module="visco_gym",
    scene="visco_gym.sim.tactile_preload_scene:TactilePreloadScene",
    frame="visco_gym.envs.schematic:tactile_preload_schematic",
    reference="visco_gym.policies.tactile_preload:clairvoyant",
    baselines="visco_gym.policies.tactile_preload:baselines",
    references="visco_gym.policies.tactile_preload:references",
    best_heuristic="sag-compensated",
    episode_keys=("preload", "transport_time", "correction", "offset", "force", "survived"),
    training_rewards={"expected": "visco_gym.wrappers:ExpectedSuccess"},
    evaluation_episodes=500,
    description="""
A two-finger gripper grasps an object, lifts it and carries it to a fixture whose clearance
bounds the object's displacement in the hand; the pads' stiffness and creep time scale are
hidden and drawn per episode. The pads read (indentation, contact radius, the sag after the
lift, grasp force) at every control interval; the robot decides how long to preload, when to
carry, how fast, and how far to lower the fixture pose for the sag it predicts at the
placement. Config: ``configs/envs/tactile_preload.yaml``; docs/envs.md.
""",
    observation="""
``Box(-1, 1, (2 + 9 k + 7,), float32)`` (k = ``sensor.history``, 4: 45 entries): decisions
taken, lifted; the last k readings, newest first, each ``(indentation_1, indentation_2,
radius_1, radius_2, shear_1, shear_2, force_1, force_2, time)`` over the sensor's full scale
(-1 where no reading yet); then half width, mass, friction, side curvature, crush force,
transport distance and load direction. The pads' material is never observed.
""",
    action="""
``Box(-1, 1, (5,), float32)``: ``(command, transport time, correction, offset, force)``. The
first step closes at the offset and force (mapped onto ``action.offset``, ``action.force``).
Before the lift command >= 0 lifts, < 0 waits one interval; once lifted command >= 0 carries
in the transport time with the correction (mapped onto ``action.transport_time``,
``action.correction``), < 0 holds one interval.
""",
    rewards="""
``success - time_cost - crush_cost``: ``w_s`` for a placement within the clearance, ``c_t`` per
second of preload, hold and transport, ``c_c max(0, F_n / F_crush - 1)^2`` at the close; every
term in ``info``, and at the carry ``expected_success``, the success's expectation over the
realized load for the episode's material (training reward ``"expected"``).
""",
    episode_end="""
Terminates at the carry (the transport and placement are resolved then). Never truncated: the
lift and the carry are forced after ``timing.max_preload`` and ``timing.max_hold``.
""",
    version_history="v0: initial version (visco-gym 0.3); the PyBullet id since visco-gym 0.6.",
)
