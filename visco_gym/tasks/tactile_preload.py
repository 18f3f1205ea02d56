"""The Tactile Preload task: feel the pads creep, then lift and place in time.

A two-finger gripper grasps an object with flat-ish sides, as in the Preload task, but the
pads' material is hidden: each episode draws a stiffness scale and a creep time scale
(:mod:`visco_gym.tasks.tactile`). The robot must carry the object a distance ``D`` and place it
into a fixture whose clearance bounds the object's displacement in the hand.

Timeline, one decision per control interval Δ:

1. **close** (the first step) at the offset ``X`` and grasp force ``F_n`` of the action, the
   object supported: normal load only; the pads read the first contact (t = 0);
2. at each later decision, **wait** one interval (the contact creeps and grows, Eqs. 14, 19-20;
   a new reading comes) or **lift** and carry the object to the fixture in the action's
   transport time ``T``. The lift is forced once the preload reaches ``timing.max_preload``;
3. the **placement**, ``T`` after the lift, with contact ages ``t_n = t_p + T``, ``t_t = T``: the
   motion's deceleration loads the object with ``P = f m a_peak`` in the direction
   ``transport.direction`` (``a_peak = 5.77 D / T^2``, the peak of a minimum-jerk move; the
   realized fraction ``f`` is uniform on ``[1 - transport.spread, 1]``). The placement succeeds
   when the grasp holds (no separation, no slip) and the object's whole displacement in the
   hand, its sag under the weight plus the load's, stays within the fixture's clearance
   (``placement.translation`` per axis, ``placement.rotation``):
   :func:`~visco_gym.tasks.common.survival_interval` with ``total=True``.

Why touch pays: a slow transport loads the grasp little but lets the contact creep under the
weight; a fast one loads it hard; a longer preload grows the contact (stiffer) but costs time.
Where the balance lies depends on the pads' stiffness and creep time scale, which only the
readings reveal: the indentation ``F / K_n(t)`` and the contact radius ``a(t)`` give the
stiffness scale from their ratio at once and the time scale from how fast they grow.

Reward: ``-c_c max(0, F_n / F_crush - 1)^2`` at the close, ``-c_t Δ`` per wait, and at the lift
``-c_t T + w_s * placed``.
"""

from __future__ import annotations

import math
from typing import TypedDict

import numpy as np
from gymnasium import spaces

from ..constants import GRAVITY
from ..model import Material
from ..model.backend import NUMPY, SCALAR
from ..model.grasp import planar_entries, planar_metrics
from . import common, tactile
from .base import StepResult, Task, TaskSpec
from .config import Param
from .rng import stream_key

MINIMUM_JERK_PEAK = 10.0 / math.sqrt(3.0)  # peak acceleration of a rest-to-rest move, x D / T^2

SCHEMA = {
    "material": common.material_param("nominal pad material (preset or moduli)"),
    "creep": common.CREEP,
    "fingertip_radius": common.FINGERTIP_RADIUS,
    "hidden": tactile.hidden_material_schema(),
    "object": {
        "half_width": Param(
            "range", [0.02, 0.04], "half the object's width between the pads", "m", 1e-3, 1.0
        ),
        "mass": Param("range", [0.1, 0.5], "object mass", "kg", 1e-3, 100.0),
        "friction": common.FRICTION,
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
    },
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
            5e-4,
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
ACTIONS = ("command", "transport_time", "offset", "force")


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
    lift: float  # 1.0 where the object is lifted and carried
    preload: float  # s, time since the close at this decision
    transport_time: float  # s
    offset: float  # m
    force: float  # N
    time_cost: float
    crush_cost: float


class TactilePreloadTask(Task):
    """Definition of the Tactile Preload task (hidden pads, touch, lift and placement)."""

    name = "tactile_preload"
    schema = SCHEMA
    random_slots = RANDOM_SLOTS

    def __init__(self, config=None, **overrides):
        super().__init__(config, **overrides)
        cfg = self.config
        self.material = Material.from_dict(cfg["material"])
        self.creep = cfg["creep"]
        self.dt = cfg["timing"]["control_interval"]
        self.max_preload_steps = math.floor(cfg["timing"]["max_preload"] / self.dt + 1e-9)
        self.horizon = self.max_preload_steps + 2  # the close, the waits, the lift
        self.history = cfg["sensor"]["history"]
        self.observed = common.resolve_observed(cfg, OBSERVED)
        self.hidden = common.resolve_observed(cfg, HIDDEN)
        self.action_bounds = {name: cfg["action"][name] for name in ACTIONS[1:]}
        curvature = cfg["object"]["curvature"]
        if 1.0 / cfg["fingertip_radius"] + curvature[0] <= 0:
            raise ValueError(
                "config key 'object.curvature': a concave side must be flatter than the pads, "
                f"1/R_f + curvature > 0; got curvature {curvature[0]!r} with "
                f"R_f {cfg['fingertip_radius']!r}"
            )
        self.scales = tactile.reading_scales(self._largest_readings())
        self.time_span = self.max_preload_steps * self.dt
        n_obs = 1 + len(tactile.READING_FIELDS) * self.history + len(OBSERVED)
        self.observation_space = spaces.Box(-1.0, 1.0, (n_obs,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (len(ACTIONS),), np.float32)
        self.reference = (1.0, 1.0, 1.0)  # no metric term: the metrics are reported, not scored

    def _largest_readings(self) -> dict:
        """Largest noiseless readings the config admits (the sensor's full scale)."""
        cfg, m = self.config, self.material
        s_low = cfg["hidden"]["stiffness_scale"][0]
        c_low, c_high = cfg["object"]["curvature"]
        f_low, f_high = cfg["action"]["force"]
        r_f = cfg["fingertip_radius"]
        g_min = m.equilibrium_ratio(self.creep)
        flattest, roundest = 1.0 / (1.0 / r_f + c_low), 1.0 / (1.0 / r_f + c_high)
        a, *_ = tactile.pad_contact(m, self.creep, f_high, flattest, g_min, 1.0, s_low)
        _, k_n, *_ = tactile.pad_contact(m, self.creep, f_high, roundest, g_min, 1.0, s_low)
        # the shear is read at the lift, before the tangential load creeps (t_t = 0)
        _, _, k_t, _ = tactile.pad_contact(m, self.creep, f_low, roundest, 1.0, 1.0, s_low)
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
        return params

    def initial_state(self, params: dict, xp=NUMPY) -> dict:
        """Return the start: not closed, no readings."""
        zero = 0.0 * params["mass"]
        return {
            "step": zero,
            "offset": zero,
            "force": zero,
            **tactile.empty_history(self.history, zero),
        }

    def observe_state(self, state: dict, xp=NUMPY) -> list:
        """Return the progress entries: the decisions taken, then the reading history."""
        return [
            2.0 * state["step"] / self.horizon - 1.0,
            *tactile.observe_history(state, self.history, self.scales, self.time_span, self.dt, xp),
        ]

    def observe_episode(self, params: dict, xp=NUMPY) -> list:
        """Return the normalized observed quantities (the hidden material is not among them)."""
        return common.observe_quantities(self.observed, params, xp)

    def decode_readings(self, observation) -> list:
        """Return the physical readings in an observation, newest first.

        Readings come at whole control intervals after the close: their times are snapped to
        that grid (the float32 observation holds them to ~1e-7 of the span).
        """
        readings = tactile.decode_history(
            observation, self.history, self.scales, self.time_span, self.dt, 1
        )
        for reading in readings:
            reading["time"] = round(reading["time"] / self.dt) * self.dt
        return readings

    # --- one step -------------------------------------------------------------------------------
    def decide(self, params: dict, state: dict, unit_action, xp=NUMPY) -> TactilePreloadDecision:
        """Return what a decision does: close (first step), wait, or lift and carry."""
        cfg_r = self.config["reward"]
        bounds = self.action_bounds
        k = state["step"]
        close = 1.0 * (k == 0)
        offset = xp.where(
            close > 0, common.from_unit(unit_action[2], bounds["offset"]), state["offset"]
        )
        force = xp.where(
            close > 0, common.from_unit(unit_action[3], bounds["force"]), state["force"]
        )
        preload = xp.maximum(k - 1.0, 0.0) * self.dt
        forced = 1.0 * (k - 1.0 >= self.max_preload_steps)
        lift = (1.0 - close) * xp.maximum(1.0 * (unit_action[0] >= 0.0), forced)
        transport_time = common.from_unit(unit_action[1], bounds["transport_time"])
        excess = xp.maximum(force / params["crush_force"] - 1.0, 0.0)
        new_state = dict(state)
        new_state.update({"step": k + 1.0, "offset": offset, "force": force})
        return {
            "state": new_state,
            "close": close,
            "lift": lift,
            "preload": preload,
            "transport_time": transport_time,
            "offset": offset,
            "force": force,
            "time_cost": cfg_r["time_cost"]
            * (lift * transport_time + (1.0 - close - lift) * self.dt),
            "crush_cost": close * cfg_r["crush_cost"] * excess * excess,
        }

    def effective_radius(self, params: dict):
        """Return the pads' effective radius on the object's sides, ``1/(1/R_f + 1/R_b)`` (m)."""
        return 1.0 / (1.0 / self.config["fingertip_radius"] + params["curvature"])

    def pad(self, params: dict, force, t_n, t_t, xp=NUMPY):
        """Return ``(a, K_n, K_t, K_m)`` of a pad at ages ``t_n``, ``t_t`` (s) of the episode."""
        m, creep, gamma = self.material, self.creep, params["time_scale"]
        if xp is SCALAR:
            g_n = m.g_kernel(t_n / gamma, creep, xp)
            g_t = 1.0 if t_t == 0 else m.g_kernel(t_t / gamma, creep, xp)
        else:
            g_n, g_t = m.g_kernel(t_n / gamma, creep, xp), m.g_kernel(t_t / gamma, creep, xp)
        return tactile.pad_contact(
            m, creep, force, self.effective_radius(params), g_n, g_t, params["stiffness_scale"], xp
        )

    def grasp(self, params: dict, offset, force, t_n, t_t, xp=NUMPY):
        """Return the planar entries and contacts of the two-finger grasp at the ages."""
        a, k_n, k_t, k_m = self.pad(params, force, t_n, t_t, xp)
        w, mu = params["half_width"], params["friction"]
        contacts = (
            (w, offset, -1.0, 0.0, k_n, k_t, k_m, force, mu, a),
            (-w, offset, 1.0, 0.0, k_n, k_t, k_m, force, mu, a),
        )
        return planar_entries((c[:7] for c in contacts), xp), contacts

    def peak_load(self, params: dict, transport_time):
        """Return the planned peak inertial load of the transport, ``m 5.77 D / T^2`` (N)."""
        return params["mass"] * MINIMUM_JERK_PEAK * params["distance"] / transport_time**2

    def placement(self, params: dict, offset, force, preload, transport_time, xp=NUMPY) -> dict:
        """Return the placement's survived load interval and whether the grasp holds the weight.

        ``{"placement_low", "placement_high", "holds", "sag", "unit_displacement"}``: loads
        (N) whose placement succeeds, 1.0 where the grasp carries the weight without slip or
        separation, the displacement under the weight alone and per newton of load (m).
        """
        entries, contacts = self.grasp(
            params, offset, force, preload + transport_time, transport_time, xp
        )
        psi = params["direction"]
        weight = (0.0, -params["mass"] * GRAVITY, 0.0)
        tol = self.config["placement"]
        low, high, d_g, d_1 = common.survival_interval(
            entries,
            contacts,
            weight,
            (xp.cos(psi), xp.sin(psi), 0.0),
            tol["translation"],
            tol["rotation"],
            xp,
            total=True,
        )
        return {
            "placement_low": low,
            "placement_high": high,
            "holds": common.holds_load(entries, contacts, weight, xp),
            "sag": xp.hypot(d_g[0], d_g[1]),
            "unit_displacement": xp.hypot(d_1[0], d_1[1]),
        }

    def measure(self, params: dict, decision: dict, xp=NUMPY) -> dict:
        """Return the readings at the decision's end, the grasp's metrics, the placement.

        The reading comes at the close (t = 0), after each wait, and at the lift (with the
        shear of the freshly loaded contact, t_t = 0+). At the lift the placement is played.
        """
        k_next, lift = decision["state"]["step"], decision["lift"]
        t = (k_next - 1.0 - lift) * self.dt  # since the close: a lift takes no time to read
        force, offset = decision["force"], decision["offset"]
        entries, contacts = self.grasp(params, offset, force, t, 0.0 * t, xp)
        a, k_n, k_t = contacts[0][9], contacts[0][4], contacts[0][5]
        g1, g2, g3 = planar_metrics(entries, xp=xp)
        indentation = force / k_n
        shear = lift * params["mass"] * GRAVITY / (2.0 * k_t)
        true = {
            "indentation_1": indentation,
            "indentation_2": indentation,
            "radius_1": a,
            "radius_2": a,
            "shear_1": shear,
            "shear_2": shear,
            "force_1": force,
            "force_2": force,
        }
        readings = tactile.read(true, params, k_next - 1.0, self.config["sensor"], t, xp)

        def play(pick):
            p = pick(params)
            test = self.placement(
                p,
                pick(offset),
                pick(force),
                pick(decision["preload"]),
                pick(decision["transport_time"]),
                xp,
            )
            load = p["load_fraction"] * self.peak_load(p, pick(decision["transport_time"]))
            inside = 1.0 * (load >= test["placement_low"]) * (load <= test["placement_high"])
            return {
                "placed": test["holds"] * inside,
                "dropped": 1.0 - test["holds"],
                "load": load,
                "placement_low": test["placement_low"],
                "placement_high": test["placement_high"],
                "sag": test["sag"],
            }

        fill = {
            "placed": 0.0,
            "dropped": 0.0,
            "load": 0.0,
            "placement_low": 0.0,
            "placement_high": 0.0,
            "sag": 0.0,
        }
        outcome = common.where_needed(lift, play, fill, xp)
        return {
            "G1": g1,
            "G2": g2,
            "G3": g3,
            "K_n": k_n,
            "K_t": k_t,
            "contact_radius": a,
            "reading": readings,
            **outcome,
        }

    def score(self, params: dict, decision: dict, measured: dict, xp=NUMPY) -> StepResult:
        """Return the decision's reward terms; the new reading joins the history."""
        lift = decision["lift"]
        state = decision["state"]
        state.update(tactile.push_reading(state, measured["reading"], self.history, xp=xp))
        placed = lift * measured["placed"]
        success = self.config["reward"]["success"] * placed
        reward = success - decision["time_cost"] - decision["crush_cost"]
        t_p, t_tr = decision["preload"], decision["transport_time"]
        info = {key: value for key, value in measured.items() if key != "reading"}
        info.update(measured["reading"])
        info.update(
            {
                "success": success,
                "time_cost": decision["time_cost"],
                "crush_cost": decision["crush_cost"],
                "reward": reward,
                "survived": placed,
                "dropped": lift * measured["dropped"],
                "lifted": lift,
                "t_n": t_p + lift * t_tr,
                "t_t": lift * t_tr,
                "t_m": lift * t_tr,
                "time_used": t_p + lift * t_tr,
                "preload": t_p,
                "transport_time": lift * t_tr,
                "offset": decision["offset"],
                "force": decision["force"],
            }
        )
        terminated = lift
        if xp is SCALAR:
            terminated = bool(terminated)
            for key in ("survived", "dropped", "lifted"):
                info[key] = bool(info[key])
        return state, reward, terminated, False, info

    # --- physics for the references and the simulated pads -----------------------------------
    def plan_value(self, params: dict, offset, force, preload, transport_time) -> np.ndarray:
        """Return a plan's expected return: close at ``(X, F_n)``, wait ``t_p``, carry in ``T``.

        The expectation is over the realized load fraction; the arguments and the episode's
        quantities (hidden ones included) broadcast, so one call evaluates a grid of plans over
        a set of materials.
        """
        cfg_r = self.config["reward"]
        test = self.placement(params, offset, force, preload, transport_time, NUMPY)
        p_max = self.peak_load(params, transport_time)
        spread = self.config["transport"]["spread"]
        low, high = test["placement_low"], test["placement_high"]
        if spread == 0:  # the load is the planned peak
            prob = 1.0 * (low <= p_max) * (high >= p_max)
        else:  # the share of [(1 - spread) P, P] inside [low, high]
            covered = np.minimum(high, p_max) - np.maximum(low, (1.0 - spread) * p_max)
            prob = np.maximum(covered, 0.0) / (spread * p_max)
        excess = np.maximum(force / params["crush_force"] - 1.0, 0.0)
        return (
            cfg_r["success"] * test["holds"] * prob
            - cfg_r["time_cost"] * (preload + transport_time)
            - cfg_r["crush_cost"] * excess * excess
        )

    def contact_law(self, params: dict):
        """Return the pads' law ``(forces, t_n, t_t) -> (K_n, K_t, K_m)`` of an episode."""

        def law(forces, t_n, t_t):
            _, k_n, k_t, k_m = self.pad(params, forces, t_n, t_t, NUMPY)
            return k_n, k_t, k_m

        return law

    def unit_action(self, command: float, transport_time=None, offset=None, force=None):
        """Return the action in [-1, 1]^4 of a physical decision (None: the range's middle)."""
        values = []
        for name, value in (
            ("transport_time", transport_time),
            ("offset", offset),
            ("force", force),
        ):
            bounds = self.action_bounds[name]
            values.append(0.0 if value is None else common.to_unit(value, bounds, xp=SCALAR))
        return np.clip(np.array([command, *values], dtype=np.float32), -1.0, 1.0)


SPEC = TaskSpec(
    name="tactile_preload",
    title="TactilePreload",
    task=TactilePreloadTask,
    module="visco_gym",
    frame="visco_gym.envs.schematic:tactile_preload_schematic",
    reference="visco_gym.policies.tactile_preload:clairvoyant",
    baselines="visco_gym.policies.tactile_preload:baselines",
    best_heuristic="creep-settled",
    episode_keys=("preload", "transport_time", "offset", "force", "survived"),
    evaluation_episodes=500,
    description="""
A two-finger gripper grasps an object and carries it to a fixture; the pads' stiffness and
creep time scale are hidden and drawn per episode. After the close the robot reads its pads
(indentation, contact radius, shear after the lift, grasp force) at every control interval and
decides when to lift and how fast to carry: a long preload grows the contact, a slow transport
lets it creep under the weight, a fast one loads it hard; the fixture's clearance bounds the
object's displacement in the hand. Config: ``configs/envs/tactile_preload.yaml``; docs/envs.md.
""",
    observation="""
``Box(-1, 1, (1 + 9 k + 7,), float32)`` (k = ``sensor.history``, 4: 44 entries): decisions
taken; the last k readings, newest first, each ``(indentation_1, indentation_2, radius_1,
radius_2, shear_1, shear_2, force_1, force_2, time)`` over the sensor's full scale (-1 where no
reading yet); then half width, mass, friction, side curvature, crush force, transport distance
and load direction. The pads' material is never observed.
""",
    action="""
``Box(-1, 1, (4,), float32)``: ``(command, transport time, offset, force)``. The first step
closes at the offset and force (mapped onto ``action.offset``, ``action.force``); at later steps
command >= 0 lifts and carries in the transport time (mapped onto ``action.transport_time``),
command < 0 waits one interval.
""",
    rewards="""
``success - time_cost - crush_cost``: ``w_s`` for a placement within the clearance, ``c_t`` per
second of preload and transport, ``c_c max(0, F_n / F_crush - 1)^2`` at the close; every term
in ``info``.
""",
    episode_end="""
Terminates at the lift (the transport and placement are resolved then). Never truncated: the
lift is forced after ``timing.max_preload``.
""",
    version_history="v0: initial version (visco-gym 0.3).",
)
