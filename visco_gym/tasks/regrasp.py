"""The Regrasp task: keep, move or lift while the best grasp angle drifts (paper §III-C, Fig. 10).

Three fingertips hold a sphere of radius r in the vertical x-z plane. Fingertip 1 is at
``phi = pi/2`` (contact ``(r, 0)``) and is viscoelastic (the configured material, viscosity
coefficient gamma drawn per episode); fingertips 2 and 3, at ``phi = 3 pi/2 -+ theta``, are
elastic. Fingertips 2-3 press with the grasp force ``F``; fingertip 1 balances them with
``F_1 = 2 F cos(theta)`` (equilibrium; ``F_1 = F`` at the symmetric grasp theta = pi/3). As
fingertip 1 creeps, the angle that maximizes the grasp quality drifts away from pi/3.

Timeline, one decision every ``timing.decision_interval`` (Δ) seconds:

- the grasp starts closed at ``theta.initial`` with the object supported (normal load only);
- each decision is **keep**, **regrasp** (move fingertips 2-3 to a new theta on the grid
  ``theta.range`` x ``theta.grid``: takes ``regrasp.duration``, during which fingertips 2-3
  slide at ``regrasp.hold_fraction`` of the force at the old angle, so the grasp is weaker;
  decisions are ignored until the move ends) or **lift** (ends the preload; the weight loads the
  contacts tangentially). The lift is forced at the first free decision after
  ``timing.max_preload``. After the lift, at every decision step inside a move the weakened
  grasp must carry the weight, or the object drops (the episode ends, no test reward);
- the perturbation comes ``D`` decisions after the lift, D uniform on the decision steps in
  ``perturbation.delay``; it is the quasi-static test of the Preload task (random direction,
  magnitude uniform on [0, P_max]) applied to the grasp of that moment; the episode ends.

Action ``(command, angle)`` in [-1, 1]^2: command < -1/3 keep, in [-1/3, 1/3] regrasp to the
grid angle nearest to ``angle`` (mapped linearly onto ``theta.range``), > 1/3 lift.

Rewards: ``-c_t Δ`` per preload interval, ``-c_r`` per regrasp, and at the perturbation
``sum_i w_i G_i / G_i_ref + w_s * survived``. Fingertip 1's ages at time t: ``t_n = t``,
``t_t = t_m = t - t_lift`` after the lift (0 before); elastic fingertips have no ages to track.
"""

from __future__ import annotations

import math
from typing import TypedDict

import numpy as np
from gymnasium import spaces

from ..model import Material
from ..model.backend import NUMPY, SCALAR
from ..model.contact import contact_radius_from_g, stiffness_from_contact_radius
from ..model.grasp import is_zero, planar_entries, planar_metrics
from . import common
from .base import StepResult, Task, TaskSpec
from .config import Param

KEEP, REGRASP, LIFT = 0, 1, 2

SCHEMA = {
    "material": common.material_param(
        "fingertip 1 material (preset, moduli or YAML file; a list: drawn per episode)"
    ),
    "others_modulus": Param(
        "float",
        359344.0,
        "Young's modulus of the elastic fingertips 2-3 (default E(0) of VHB 4910)",
        "Pa",
        1.0,
        1e12,
    ),
    "creep": common.CREEP,
    "fingertip_radius": common.FINGERTIP_RADIUS,
    "gamma": common.gamma_param("viscosity coefficient of fingertip 1 (Eq. 11)"),
    "force": Param("range", [3.0, 8.0], "grasp force F of fingertips 2-3", "N", 1e-3, 1e4),
    "object": {
        "radius": Param(
            "range", [0.03, 0.05], "sphere radius (also the contacts' R_b)", "m", 1e-3, 1.0
        ),
        "mass": Param("range", [0.05, 0.3], "sphere mass", "kg", 1e-3, 100.0),
        "friction": common.FRICTION,
    },
    "theta": {
        "initial": Param(
            "float", math.pi / 3, "theta of the first grasp (snapped to the grid)", "rad", 0.01, 3.1
        ),
        "range": Param("range", [0.6, 1.3], "theta reachable by a regrasp", "rad", 0.01, 3.1),
        "grid": Param(
            "int", 15, "number of reachable angles, evenly spaced over the range", "", 2, 1000
        ),
    },
    "regrasp": {
        "duration": Param(
            "float", 0.5, "time a regrasp takes (a whole number of decisions)", "s", 0.0, 100.0
        ),
        # > 0: a grasp let go entirely while it moves has no stiffness to measure
        "hold_fraction": Param(
            "float",
            0.3,
            "force fraction of fingertips 2-3 while they move (> 0)",
            "",
            0.0,
            1.0,
            open_low=True,
        ),
    },
    "perturbation": common.perturbation_schema(
        [2.0, 6.0],
        0.1,
        delay=Param(
            "range",
            [0.5, 4.0],
            "time from the lift to the perturbation (uniform on decisions)",
            "s",
            0.0,
            1e4,
        ),
    ),
    "tolerance": common.tolerance_schema(),
    "timing": {
        "decision_interval": Param("float", 0.25, "time between decisions, Δ", "s", 1e-3, 100.0),
        "max_preload": Param("float", 5.0, "the lift is forced after this time", "s", 0.0, 1e4),
        **common.simulation_timing_schema(),
    },
    "reward": common.reward_schema(
        regrasp_cost=Param("float", 0.02, "c_r, cost per regrasp", "", 0.0, 1e3),
        reference={
            "force": Param("float", 5.0, "reference grasp: force", "N", 1e-3, 1e4),
            "radius": Param("float", 0.04, "reference grasp: sphere radius", "m", 1e-3, 1.0),
        },
    ),
}

OBSERVED = (
    ("gamma", ("gamma",), True),
    ("force", ("force",), False),
    ("radius", ("object", "radius"), False),
    ("mass", ("object", "mass"), False),
    ("friction", ("object", "friction"), False),
    ("max_force", ("perturbation", "max_force"), False),
)
RANDOM_SLOTS = len(OBSERVED) + 3  # observed quantities, perturbation delay, direction, magnitude


def _steps(seconds: float, interval: float, key: str) -> int:
    steps = seconds / interval
    if abs(steps - round(steps)) > 1e-9:
        raise ValueError(
            f"config key {key!r}: must be a whole number of decision intervals ({interval!r} s), "
            f"got {seconds!r}"
        )
    return round(steps)


def _is_one(value) -> bool:
    return is_zero(value - 1.0) if isinstance(value, int | float) else False


class RegraspParams(TypedDict):
    """One Regrasp episode's quantities (floats, or arrays over a batch); SI units.

    The drawn ones, then the contacts of the elastic fingertips 2-3 at the full force, which
    are constant over an episode and so derived once when it is drawn.
    """

    gamma: float  # viscosity coefficient of fingertip 1 (Eq. 11)
    force: float  # N, grasp force F of fingertips 2-3
    radius: float  # m, sphere radius
    mass: float  # kg
    friction: float
    max_force: float  # N, P_max
    delay: float  # decision steps from the lift to the perturbation
    direction: float  # rad
    magnitude: float  # N
    effective_radius: float  # m, 1 / (1/R_f + 1/r) of every contact
    elastic_contact_radius: float  # m, a of fingertips 2-3
    elastic_k_n: float  # N/m, fingertips 2-3
    elastic_k_t: float  # N/m
    elastic_k_m: float  # N m/rad


class RegraspState(TypedDict):
    """Where an episode stands, counted in decision steps (floats, or arrays over a batch)."""

    step: float  # decisions taken
    lifted: float  # 1.0 once lifted
    lift_step: float  # the step of the lift
    theta_index: float  # grid index of fingertips 2-3 now
    move_left: float  # decisions until the move under way ends
    target_index: float  # grid index the move goes to


class RegraspDecision(TypedDict):
    """What one decision did (:meth:`RegraspTask.decide`): a scene plays it."""

    state: RegraspState  # after the interval
    lift: float  # 1.0 where the lift begins
    regrasp: float  # 1.0 where a move begins
    arrived: float  # 1.0 where no move is under way at the interval's end
    test: float  # 1.0 where the perturbation comes at the interval's end
    regrasp_cost: float
    time_cost: float


class RegraspTask(Task):
    """Definition of the Regrasp task, shared by its analytic and simulated environments."""

    name = "regrasp"
    schema = SCHEMA
    random_slots = RANDOM_SLOTS
    # (not batch_starts: its delay, an int of steps, is a float in a batch)

    def __init__(self, config=None, **overrides):
        super().__init__(config, **overrides)
        cfg = self.config
        self.others = Material.elastic(cfg["others_modulus"], self.material.nu, "fingertips 2-3")
        self.creep = cfg["creep"]
        self.dt = cfg["timing"]["decision_interval"]
        self.max_preload_steps = _steps(cfg["timing"]["max_preload"], self.dt, "timing.max_preload")
        self.move_steps = _steps(cfg["regrasp"]["duration"], self.dt, "regrasp.duration")
        delay = cfg["perturbation"]["delay"]
        self.delay_steps = (
            max(1, math.ceil(delay[0] / self.dt - 1e-9)),
            max(1, math.floor(delay[1] / self.dt + 1e-9)),
        )
        if self.delay_steps[0] > self.delay_steps[1]:
            raise ValueError(
                "config key 'perturbation.delay': holds no decision step of "
                f"{self.dt!r} s, got {list(delay)!r}"
            )
        low, high = cfg["theta"]["range"]
        self.thetas = np.linspace(low, high, cfg["theta"]["grid"])
        initial = cfg["theta"]["initial"]
        if not low <= initial <= high:
            raise ValueError(
                "config key 'theta.initial': must lie in theta.range "
                f"{[low, high]!r}, got {initial!r}"
            )
        if high >= math.pi / 2:
            raise ValueError(
                "config key 'theta.range': fingertip 1 balances 2 F cos(theta), "
                f"so theta < pi/2; got {high!r}"
            )
        self.initial_index = int(np.argmin(np.abs(self.thetas - initial)))
        self._cos_grid, self._sin_grid = np.cos(self.thetas), np.sin(self.thetas)
        self._cos_list, self._sin_list = self._cos_grid.tolist(), self._sin_grid.tolist()
        self.observed = common.resolve_observed(cfg, OBSERVED)
        self.horizon = self.max_preload_steps + self.move_steps + self.delay_steps[1]
        self.observation_space = spaces.Box(-1.0, 1.0, (len(OBSERVED) + 6,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        ref = cfg["reward"]["reference"]
        ref_params = {
            "gamma": 1.0,
            "force": ref["force"],
            "radius": ref["radius"],
            "friction": 1.0,
            "mass": 0.0,
        }
        state = self.grasp(ref_params, 0.0, 0.0, math.pi / 3, 1.0, SCALAR, direction=0.0)
        self.reference = (state["G1"], state["G2"], state["G3"])

    # --- episodes -------------------------------------------------------------------------------
    def sample(self, u) -> RegraspParams:
        """Draw the episode from ``RANDOM_SLOTS`` uniforms; derive the elastic contacts."""
        params = common.draw_observed(self.observed, u)
        n_obs = len(OBSERVED)
        d_lo, d_hi = self.delay_steps
        floor = math.floor if isinstance(u[n_obs], float) else np.floor
        params["delay"] = d_lo + floor(u[n_obs] * (d_hi - d_lo + 1))
        params["direction"], params["magnitude"] = common.draw_perturbation(
            u[n_obs + 1], u[n_obs + 2], params["max_force"], self.config["perturbation"]
        )
        xp = SCALAR if isinstance(u[0], float) else NUMPY
        radius, a_2, (k_n, k_t, k_m) = self.elastic_contacts(params, xp)
        self.draw_material(params, u)
        params.update(
            {
                "effective_radius": radius,
                "elastic_contact_radius": a_2,
                "elastic_k_n": k_n,
                "elastic_k_t": k_t,
                "elastic_k_m": k_m,
            }
        )
        return params

    def initial_state(self, params: dict, xp=NUMPY) -> RegraspState:
        """Return the start: no decision taken, not lifted, at ``theta.initial``."""
        zero = 0.0 * params["gamma"]
        return {
            "step": zero,
            "lifted": zero,
            "lift_step": zero,
            "theta_index": zero + self.initial_index,
            "move_left": zero,
            "target_index": zero + self.initial_index,
        }

    def observe_state(self, state: dict, xp=NUMPY) -> list:
        """Return the progress entries of the observation (normalized to [-1, 1])."""
        n_theta = len(self.thetas) - 1
        since_lift = (state["step"] - state["lift_step"]) * state["lifted"]
        return [
            2.0 * state["step"] / self.horizon - 1.0,
            2.0 * state["lifted"] - 1.0,
            2.0 * since_lift / self.delay_steps[1] - 1.0,
            2.0 * state["theta_index"] / n_theta - 1.0,
            2.0 * state["move_left"] / max(self.move_steps, 1) - 1.0,
            2.0 * state["target_index"] / n_theta - 1.0,
        ]

    def observe_episode(self, params: dict, xp=NUMPY) -> list:
        """Return the entries describing the episode, constant over it (normalized to [-1, 1])."""
        return common.observe_quantities(self.observed, params, xp)

    def observe(self, params: dict, state: dict, xp=NUMPY) -> list:
        """Return the whole observation: progress entries, then episode entries."""
        return self.observe_state(state, xp) + self.observe_episode(params, xp)

    def theta_index_of(self, unit_angle):
        """Return the grid index nearest to a normalized angle in [-1, 1]."""
        return common.grid_index_of(unit_angle, len(self.thetas) - 1)

    def unit_action(self, command: int, index: int) -> np.ndarray:
        """Return the action in [-1, 1]^2 that performs ``command`` toward grid angle ``index``."""
        angle = 2.0 * index / (len(self.thetas) - 1) - 1.0
        return np.array([{KEEP: -1.0, REGRASP: 0.0, LIFT: 1.0}[command], angle], dtype=np.float32)

    def command_of(self, unit_command):
        """KEEP, REGRASP or LIFT for a normalized command."""
        return common.command_of(unit_command)

    # --- physics --------------------------------------------------------------------------------
    def _trig(self, index, xp):
        """``(cos, sin)`` of grid angles by lookup."""
        if xp is SCALAR:
            i = int(index)
            return self._cos_list[i], self._sin_list[i]
        i = index.astype(np.intp)
        return self._cos_grid[i], self._sin_grid[i]

    def theta(self, index, xp=NUMPY):
        """Return the grid angle (rad) of an index."""
        low, high = self.config["theta"]["range"]
        return low + index * (high - low) / (len(self.thetas) - 1)

    def contacts(self, params: dict, t, t_lifted, theta, force_fraction, xp=NUMPY, cos_sin=None):
        """Planar K entries and contacts ``(x, z, n_x, n_z, K_n, K_t, K_m, F_n, mu, a)``.

        ``cos_sin`` may pass ``(cos theta, sin theta)`` already known (a grid lookup).
        """
        r, gamma, mu = params["radius"], params["gamma"], params["friction"]
        creep = self.creep
        cos, sin = (xp.cos(theta), xp.sin(theta)) if cos_sin is None else cos_sin
        radius, a_2, k2 = self.elastic_contacts(params, xp)
        if not _is_one(force_fraction):  # a ~ F^(1/3): K_n, K_t ~ a, K_m ~ a^3
            scale = xp.cbrt(force_fraction)
            a_2, k2 = a_2 * scale, (k2[0] * scale, k2[1] * scale, k2[2] * scale**3)
        force = params["force"] * force_fraction
        force_1 = 2.0 * force * cos

        def fingertip_1(m):  # the episode's material (one of a list, drawn per episode)
            if xp is SCALAR:
                g_n = m.g_kernel(t / gamma, creep, xp)
                g_t = m.g_kernel(t_lifted / gamma, creep, xp)
            else:  # both ages in one pass
                ages = np.stack(np.broadcast_arrays(t, t_lifted))
                g_n, g_t = m.g_kernel(ages / gamma, creep, xp)
            a = contact_radius_from_g(m, creep, force_1, radius, g_n, xp)
            return a, stiffness_from_contact_radius(m, creep, a, g_n, g_t, g_t)

        a_1, k1 = self.by_material(params, fingertip_1)
        contacts = (
            (r, 0.0, -1.0, 0.0, *k1, force_1, mu, a_1),
            (-r * cos, -r * sin, cos, sin, *k2, force, mu, a_2),
            (-r * cos, r * sin, cos, -sin, *k2, force, mu, a_2),
        )
        return planar_entries((c[:7] for c in contacts), xp), contacts

    def elastic_contacts(self, params: dict, xp):
        """Effective radius, contact radius and stiffness of fingertips 2-3 at the full force.

        Constant over an episode: :meth:`sample` derives them into the episode's parameters.
        """
        if "effective_radius" in params:
            return (
                params["effective_radius"],
                params["elastic_contact_radius"],
                (params["elastic_k_n"], params["elastic_k_t"], params["elastic_k_m"]),
            )
        radius = 1.0 / (1.0 / self.config["fingertip_radius"] + 1.0 / params["radius"])
        a_2 = contact_radius_from_g(self.others, self.creep, params["force"], radius, 1.0, xp)
        return (
            radius,
            a_2,
            stiffness_from_contact_radius(self.others, self.creep, a_2, 1.0, 1.0, 1.0),
        )

    def pad_stiffness(self, params: dict, forces, t_n, t_t, xp=NUMPY):
        """``(K_n, K_t, K_m)`` of fingertips 1-3 at normal forces ``forces[..., i]`` (N).

        Fingertip 1 is viscoelastic at ages ``t_n`` and ``t_t`` (= ``t_m``, s); fingertips 2-3
        are elastic. The law :meth:`contacts` uses, for the simulated pads, whose forces are
        measured (in the analytic grasp they follow from theta). Each result has the shape of
        ``forces``, last axis the fingertip.
        """
        creep, gamma = self.creep, params["gamma"]
        radius = self.elastic_contacts(params, xp)[0]
        forces = np.asarray(forces, dtype=float)

        def fingertip_1(m):  # the episode's material
            g_n, g_t = m.g_kernel(t_n / gamma, creep, xp), m.g_kernel(t_t / gamma, creep, xp)
            a_1 = contact_radius_from_g(m, creep, forces[..., :1], radius, g_n, xp)
            return stiffness_from_contact_radius(m, creep, a_1, g_n, g_t, g_t)

        k_1 = self.by_material(params, fingertip_1)
        a_2 = contact_radius_from_g(self.others, creep, forces[..., 1:], radius, 1.0, xp)
        k_2 = stiffness_from_contact_radius(self.others, creep, a_2, 1.0, 1.0, 1.0)
        return common.fingertip_columns(k_1, k_2, forces)

    def survival(self, params: dict, entries, contacts, xp=NUMPY, direction=None) -> dict:
        """Survival interval of the perturbation magnitude, and the sag under the weight."""
        return common.perturbation_test(
            entries, contacts, params, self.config["tolerance"], xp, direction
        )

    def grasp(
        self, params: dict, t, t_lifted, theta, force_fraction, xp=NUMPY, direction=None
    ) -> dict:
        """Metrics and survival interval of the grasp at ``t`` (``t_lifted`` s after the lift)."""
        entries, contacts = self.contacts(params, t, t_lifted, theta, force_fraction, xp)
        g1, g2, g3 = planar_metrics(entries, xp=xp)
        return {
            "G1": g1,
            "G2": g2,
            "G3": g3,
            **self.survival(params, entries, contacts, xp, direction),
        }

    def holds_weight(self, state: dict):
        """Whether a grasp survives the weight alone (P = 0 in its survival interval)."""
        return 1.0 * (state["survival_low"] <= 0.0) * (state["survival_high"] >= 0.0)

    def test_reward(self, grasp: dict, survived):
        """Return the test's ``(metric, survival)`` reward terms of a grasp."""
        weights = self.config["reward"]["metric_weights"]
        metric = common.metric_term(
            (grasp["G1"], grasp["G2"], grasp["G3"]), self.reference, weights
        )
        return metric, self.config["reward"]["survival"] * survived

    # --- one decision ---------------------------------------------------------------------------
    def decide(self, params: dict, state: dict, unit_action, xp=NUMPY) -> RegraspDecision:
        """Return what one decision does: the new state, the events of the interval, its costs."""
        cfg_r = self.config["reward"]
        k, lifted, lift_step = state["step"], state["lifted"], state["lift_step"]
        index, move_left, target = state["theta_index"], state["move_left"], state["target_index"]
        free = 1.0 * (move_left <= 0)
        command = self.command_of(unit_action[0])
        wanted = self.theta_index_of(unit_action[1])

        forced = (1.0 - lifted) * (k >= self.max_preload_steps)
        lift = free * (1.0 - lifted) * xp.maximum(1.0 * (command == LIFT), forced)
        regrasp = (
            free * (1.0 - lift) * (command == REGRASP) * (wanted != index) * (self.move_steps > 0)
        )
        regrasp_cost = cfg_r["regrasp_cost"] * regrasp

        lifted_next = lifted + lift
        lift_next = xp.where(lift > 0, k, lift_step)
        move_next = xp.where(regrasp > 0, 1.0 * self.move_steps, move_left)
        target_next = xp.where(regrasp > 0, wanted, target)
        time_cost = cfg_r["time_cost"] * self.dt * (1.0 - lifted_next)

        k_next = k + 1.0
        move_next = xp.maximum(move_next - 1.0, 0.0)
        arrived = 1.0 * (move_next <= 0)
        index_next = xp.where(arrived > 0, target_next, index)
        new_state = {
            "step": k_next,
            "lifted": lifted_next,
            "lift_step": lift_next,
            "theta_index": index_next,
            "move_left": move_next,
            "target_index": target_next,
        }
        return {
            "state": new_state,
            "lift": lift,
            "regrasp": regrasp,
            "arrived": arrived,
            # the test comes at the interval's end, unless the object drops first
            "test": lifted_next * (k_next - lift_next == params["delay"]),
            "regrasp_cost": regrasp_cost,
            "time_cost": time_cost,
        }

    def measure(self, params: dict, decision: dict, xp=NUMPY) -> dict:
        """Return the analytic grasp at the interval's end, a drop in a move, the test's outcome.

        While fingertips 2-3 move after the lift, the weakened grasp must carry the weight or
        the object drops; a test that comes draws survival from the grasp's survived interval.
        """
        state = decision["state"]
        k_next, lift_next, lifted_next = state["step"], state["lift_step"], state["lifted"]
        arrived = decision["arrived"]
        hold_fraction = self.config["regrasp"]["hold_fraction"]
        fraction = 1.0 + (1.0 - arrived) * (hold_fraction - 1.0)  # weakened while moving
        since_lift = (k_next - lift_next) * lifted_next

        # The grasp of this moment, and the perturbation test where it comes now.
        entries, contacts = self.contacts(
            params,
            k_next * self.dt,
            since_lift * self.dt,
            None,
            fraction,
            xp,
            cos_sin=self._trig(state["theta_index"], xp),
        )
        g1, g2, g3 = planar_metrics(entries, xp=xp)

        # While fingertips 2-3 move after the lift, the weakened grasp must carry the weight.
        in_transit = lifted_next * (1.0 - arrived)
        drop = 0.0 * k_next
        if xp is not SCALAR or in_transit:
            weight = (0.0, -params["mass"] * common.GRAVITY, 0.0)
            drop = in_transit * (1.0 - common.holds_load(entries, contacts, weight, xp))
        event = (1.0 - drop) * decision["test"]

        def test(pick):
            interval = self.survival(pick(params), pick(entries), pick(contacts), xp)
            p = pick(params["magnitude"])
            return {
                "survived": 1.0 * (p >= interval["survival_low"]) * (p <= interval["survival_high"])
            }

        survived = event * common.where_needed(event, test, {"survived": 0.0}, xp)["survived"]
        return {"G1": g1, "G2": g2, "G3": g3, "dropped": drop, "survived": survived}

    def score(self, params: dict, decision: dict, measured: dict, xp=NUMPY) -> StepResult:
        """Return the decision's reward: its costs, and the test reward where the test came.

        Measured quantities beyond G1-G3, ``dropped`` and ``survived`` (a simulation's contact
        ages, displacements, physics steps) pass through to ``info``.
        """
        state = decision["state"]
        k_next, lift_next, lifted_next = state["step"], state["lift_step"], state["lifted"]
        drop = 1.0 * measured["dropped"]
        event = (1.0 - drop) * decision["test"]
        survived = event * measured.get("survived", 0.0)
        g1, g2, g3 = measured["G1"], measured["G2"], measured["G3"]
        metric, survival = self.test_reward({"G1": g1, "G2": g2, "G3": g3}, survived)
        metric = event * metric
        reward = -decision["regrasp_cost"] - decision["time_cost"] + metric + survival
        terminated = 1.0 * ((event + drop) > 0)
        t = k_next * self.dt
        since_lift = (k_next - lift_next) * self.dt * lifted_next
        info = {
            "regrasp_cost": decision["regrasp_cost"],
            "time_cost": decision["time_cost"],
            "t_n": t,
            "t_t": since_lift,
            "t_m": since_lift,
            "time_used": t,
            "theta": self.theta(state["theta_index"], xp),
            "lifted": lifted_next,
            "regrasped": decision["regrasp"],
        }
        info.update(measured)  # a simulation's own ages and measurements win
        info.update(
            {
                "survived": survived,
                "metric": metric,
                "survival": survival,
                "reward": reward,
                "dropped": drop,
                "perturbed": event,
            }
        )
        if xp is SCALAR:
            terminated = bool(terminated)
            for key in ("survived", "lifted", "regrasped", "dropped", "perturbed"):
                info[key] = bool(info[key])
        return state, reward, terminated, False, info

    # --- physics for the simulated pads ---------------------------------------------------------
    def contact_law(self, params: dict):
        """Return the pads' law ``(forces, t_n, t_t) -> (K_n, K_t, K_m)`` of an episode."""

        def law(forces, t_n, t_t):
            return self.pad_stiffness(params, forces, t_n, t_t, NUMPY)

        return law


SPEC = TaskSpec(
    name="regrasp",
    title="Regrasp",
    task=RegraspTask,
    module="visco_gym",
    scene="visco_gym.sim.regrasp_scene:RegraspScene",
    frame="visco_gym.envs.schematic:regrasp_schematic",
    reference="visco_gym.policies.regrasp:optimum",
    baselines="visco_gym.policies.regrasp:baselines",
    best_heuristic="never-regrasp",
    plot_actions="visco_gym.policies.regrasp:plot_actions",
    episode_keys=("G1", "G2", "G3"),
    trace_keys={"thetas": "theta"},
    training_rewards={"expected": "visco_gym.wrappers:ExpectedSurvival"},
    evaluation_episodes=500,
    description="""
Three fingertips hold a sphere (paper §III-C, Fig. 10): fingertip 1 is viscoelastic, 2-3
elastic; as fingertip 1 creeps, the angle that maximizes the grasp quality drifts away from
pi/3. Every decision interval: keep, regrasp fingertips 2-3 to a grid angle (a move with a
weakened grasp) or lift; the perturbation test comes a random number of decisions after the
lift. Config: ``configs/envs/regrasp.yaml``; docs/envs.md.
""",
    observation="""
``Box(-1, 1, (12,), float32)``: time since the start, lifted flag, time since the lift, current
angle, remaining move time, target angle, then gamma (log), F, sphere radius, mass, friction,
P_max (Markov: the optimal policy needs nothing else).
""",
    action="""
``Box(-1, 1, (2,), float32)``: ``(command, angle)``; command < -1/3 keep, in [-1/3, 1/3] regrasp
to the grid angle nearest ``angle`` (mapped onto ``theta.range``), > 1/3 lift.
""",
    rewards="""
``-c_t Δ`` per decision before the lift, ``-c_r`` per regrasp, and at the test
``sum_i w_i G_i / G_i_ref + w_s * survived``; every term in ``info``.
""",
    episode_end="""
Terminates at the perturbation test, or when the object drops during a move after the lift.
Never truncated (the lift is forced after ``timing.max_preload``).
""",
    version_history="v0: initial version (visco-gym 0.1).",
)
