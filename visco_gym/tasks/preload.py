"""The Preload task: when to lift, where to grasp and how hard (paper §III-B, Figs. 6-8, 13).

A two-finger parallel gripper grasps an object with flat-ish sides. One decision per episode:

1. **close** to the grasp force ``F_n`` at contact offset ``X`` (above the centre of mass for
   ``X > 0``) with the object supported: normal load only, the contacts grow (Eqs. 19-20);
2. **preload** for the chosen duration ``t_p``;
3. **lift**: gravity loads both contacts tangentially (Eqs. 16-18 in ``t_t``); no torsional load,
   as the weight acts in the plane of the two contacts;
4. **hold** for the episode's hold time ``t_h``;
5. **perturbation test**: a force of random direction (one of ``perturbation.directions``
   equally spaced in the grasp plane) and magnitude uniform on ``[0, P_max]`` at the centre of
   mass (:func:`~visco_gym.tasks.common.survival_interval`).

At the perturbation the contact ages are ``t_n = t_p + t_h``, ``t_t = t_h``, ``t_m = 0``. The
reward is ``sum_i w_i G_i / G_i_ref + w_s survived - c_t t_p - c_c max(0, F_n / F_crush - 1)^2``:
a longer preload stiffens the contacts but costs time, a larger force stiffens them and holds
the weight by friction but can crush the object, and the offset trades G2 (up with |X|) against
G3 and the moment a perturbation causes about the contacts.
"""

from __future__ import annotations

from typing import TypedDict

import numpy as np
from gymnasium import spaces

from ..model.backend import NUMPY, SCALAR
from ..model.cases import two_finger
from ..model.contact import contact_radius_from_g, stiffness_from_contact_radius
from ..model.grasp import planar_metrics
from . import common
from .base import StepResult, Task, TaskSpec
from .config import Param

SCHEMA = {
    "material": common.material_param(
        "fingertip material (preset, moduli or YAML file; a list: drawn per episode)"
    ),
    "creep": common.CREEP,
    "fingertip_radius": common.FINGERTIP_RADIUS,
    "gamma": common.gamma_param("viscosity coefficient of the pads per episode (Eq. 11)"),
    "hold_time": Param(
        "range", [0.5, 3.0], "hold after the lift, before the perturbation", "s", 0.0, 1e4
    ),
    "object": common.two_finger_object_schema(),
    "perturbation": common.perturbation_schema([1.0, 5.0], 1.0),
    "tolerance": common.tolerance_schema(),
    "action": {
        "preload": Param("range", [0.0, 10.0], "preload duration t_p", "s", 0.0, 1e4),
        "offset": Param(
            "range", [-0.02, 0.02], "contact offset X from the centre of mass", "m", -1.0, 1.0
        ),
        "force": Param("range", [1.0, 15.0], "grasp force F_n per finger", "N", 1e-3, 1e4),
    },
    "reward": common.reward_schema(
        crush_cost=Param(
            "float", 2.0, "c_c, cost of (F_n / F_crush - 1)^2 beyond the limit", "", 0.0, 1e6
        ),
        reference={
            "force": Param("float", 5.0, "reference grasp: force", "N", 1e-3, 1e4),
            "offset": Param("float", 0.01, "reference grasp: offset", "m", -1.0, 1.0),
            "half_width": Param("float", 0.03, "reference grasp: half width", "m", 1e-3, 1.0),
        },
    ),
    "timing": common.simulation_timing_schema(),
}

# Observed episode quantities, in observation order: (name, config path, log-scaled).
OBSERVED = (
    ("gamma", ("gamma",), True),
    ("hold_time", ("hold_time",), False),
    ("max_force", ("perturbation", "max_force"), False),
    ("half_width", ("object", "half_width"), False),
    ("mass", ("object", "mass"), False),
    ("friction", ("object", "friction"), False),
    ("curvature", ("object", "curvature"), False),
    ("crush_force", ("object", "crush_force"), False),
)
ACTIONS = ("preload", "offset", "force")
RANDOM_SLOTS = len(OBSERVED) + 2  # observed quantities, then perturbation direction and magnitude


class PreloadParams(TypedDict):
    """One Preload episode's drawn quantities (floats, or arrays over a batch); SI units."""

    gamma: float  # viscosity coefficient of the pads (Eq. 11)
    hold_time: float  # s
    max_force: float  # N, P_max
    half_width: float  # m
    mass: float  # kg
    friction: float
    curvature: float  # 1/m
    crush_force: float  # N
    direction: float  # rad, of the perturbation in the grasp plane
    magnitude: float  # N, of the perturbation


class PreloadDecision(TypedDict):
    """The episode's one decision, physical: preload ``t_p`` (s), offset ``X`` (m), ``F_n`` (N)."""

    state: dict  # nothing evolves: the state stays empty
    preload: float
    offset: float
    force: float


class PreloadTask(Task):
    """Definition of the Preload task, shared by its analytic and simulated environments.

    ``PreloadTask(config=None, **overrides)``: ``config`` a YAML path or mapping (see
    ``configs/envs/preload.yaml``); overrides by top-level key or dotted key.
    """

    name = "preload"
    schema = SCHEMA
    random_slots = RANDOM_SLOTS
    batch_starts = True  # its batch draw is one episode's, bitwise (test_analytic_envs)

    def __init__(self, config=None, **overrides):
        super().__init__(config, **overrides)
        cfg = self.config
        self.creep = cfg["creep"]
        self.observed = common.resolve_observed(cfg, OBSERVED)
        self.action_bounds = [cfg["action"][name] for name in ACTIONS]
        self.observation_space = spaces.Box(-1.0, 1.0, (len(OBSERVED),), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (len(ACTIONS),), np.float32)
        ref = cfg["reward"]["reference"]
        self.reference = tuple(
            float(g)
            for g in two_finger(
                ref["offset"],
                0.0,
                ref["force"],
                "normal",
                ref["half_width"],
                [self.material] * 2,
                self.creep,
                cfg["fingertip_radius"],
            )
        )
        common.check_side_curvature(cfg)

    # --- episodes -------------------------------------------------------------------------------
    def sample(self, u) -> PreloadParams:
        """Draw the episode parameters from ``RANDOM_SLOTS`` uniforms (floats, or arrays)."""
        params = common.draw_observed(self.observed, u)
        n = len(OBSERVED)
        params["direction"], params["magnitude"] = common.draw_perturbation(
            u[n], u[n + 1], params["max_force"], self.config["perturbation"]
        )
        self.draw_material(params, u)
        return params

    def initial_state(self, params: dict, xp=NUMPY) -> dict:
        """Nothing evolves before the single decision."""
        return {}

    def observe_state(self, state: dict, xp=NUMPY) -> list:
        """Nothing of the observation changes within an episode."""
        return []

    def observe_episode(self, params: dict, xp=NUMPY) -> list:
        """Return normalized observation entries (each in [-1, 1]) of the observed quantities."""
        return common.observe_quantities(self.observed, params, xp)

    def observe(self, params: dict, state: dict | None = None, xp=NUMPY) -> list:
        """Return the observation: the episode entries (nothing changes within an episode)."""
        return self.observe_episode(params, xp)

    def decide(self, params: dict, state: dict, unit_action, xp=NUMPY) -> PreloadDecision:
        """Return the one decision of the episode: the physical preload, offset and force."""
        preload, offset, force = self.decode(unit_action)
        return {"state": state, "preload": preload, "offset": offset, "force": force}

    def measure(self, params: dict, decision: dict, xp=NUMPY) -> dict:
        """Return the analytic grasp at the test and the survival of the drawn perturbation.

        :meth:`evaluate` at the decision, ``survived`` (the drawn magnitude inside the survived
        interval) and the perturbation's ``displacement`` (m).
        """
        state = self.evaluate(
            params, decision["preload"], decision["offset"], decision["force"], xp
        )
        p = params["magnitude"]
        survived = (p >= state["survival_low"]) & (p <= state["survival_high"])
        if xp is SCALAR:
            survived = bool(survived)
        state["survived"] = survived
        state["displacement"] = p * state["unit_displacement"]
        return state

    def score(self, params: dict, decision: dict, measured: dict, xp=NUMPY) -> StepResult:
        """Return the episode's end: every reward term of the measured grasp (one step ends it)."""
        preload, force = decision["preload"], decision["force"]
        info = dict(measured)
        info.update(self.reward_terms(params, measured, preload, force, 1.0 * measured["survived"]))
        info["survived"] = measured["survived"]
        info["time_used"] = preload + params["hold_time"]
        info["preload"], info["offset"], info["force"] = preload, decision["offset"], force
        return decision["state"], info["reward"], True, False, info

    def decode(self, unit_action):
        """Return the physical ``(t_p, X, F_n)`` of an action in [-1, 1]^3 (checked, clipped)."""
        return tuple(common.from_unit(unit_action[i], b) for i, b in enumerate(self.action_bounds))

    # --- physics --------------------------------------------------------------------------------
    def contact_law(self, params: dict):
        """Return the pads' law ``(forces, t_n, t_t) -> (K_n, K_t, K_m)`` of an episode."""

        def law(forces, t_n, t_t):
            k_n, k_t, k_m, _ = self.pad_stiffness(params, forces, t_n, t_t, NUMPY)
            return k_n, k_t, k_m

        return law

    def pad_stiffness(self, params: dict, force, t_n, t_t, xp=NUMPY):
        """Return ``(K_n, K_t, K_m, a)`` of a pad at ages ``t_n``, ``t_t`` (t_m = 0).

        The task's one contact law, used by the analytic twin and by the simulated pads alike
        (:meth:`contact_law`).
        """
        creep, gamma = self.creep, params["gamma"]
        radius = 1.0 / (1.0 / self.config["fingertip_radius"] + params["curvature"])

        def law(m):  # the episode's material (one of a list, drawn per episode)
            g_n = m.g_kernel(t_n / gamma, creep, xp)
            g_t = m.g_kernel(t_t / gamma, creep, xp)
            a = contact_radius_from_g(m, creep, force, radius, g_n, xp)
            return (*stiffness_from_contact_radius(m, creep, a, g_n, g_t, 1.0), a)

        return self.by_material(params, law)

    def evaluate(
        self, params: dict, preload, offset, force, xp=NUMPY, direction=None, score_dropped=False
    ) -> dict:
        """Contact state, metrics and survival at the perturbation (quasi-static, analytic).

        ``score_dropped`` keeps the metrics of a grasp that drops the object (an upper bound of
        the reward that is smooth in the action, for the optimum's error bound).
        """
        cfg = self.config
        hold = params["hold_time"]
        t_n = preload + hold
        k_n, k_t, k_m, a = self.pad_stiffness(params, force, t_n, hold, xp)
        w, mu = params["half_width"], params["friction"]
        contacts = common.two_finger_contacts(w, offset, k_n, k_t, k_m, force, mu, a)
        entries = common.mirror_pads_entries(w, offset, k_n, k_t, k_m)
        g1, g2, g3 = planar_metrics(entries, xp=xp)
        test = common.perturbation_test(entries, contacts, params, cfg["tolerance"], xp, direction)
        # A grasp that cannot carry the weight (P = 0 outside the survived interval) drops the
        # object at the lift: no grasp is left to score at the test.
        holds = 1.0 * (test["survival_low"] <= 0.0) * (test["survival_high"] >= 0.0)
        if not score_dropped:
            g1, g2, g3 = g1 * holds, g2 * holds, g3 * holds
        return {
            "G1": g1,
            "G2": g2,
            "G3": g3,
            "K_n": k_n,
            "K_t": k_t,
            "K_m": k_m,
            "t_n": t_n,
            "t_t": hold,
            "t_m": 0.0 * hold,
            "dropped": 1.0 - holds,
            **test,
        }

    def reward_terms(self, params: dict, state: dict, preload, force, survived) -> dict:
        """Every reward term (config keys under ``reward``) and their sum ``reward``."""
        r = self.config["reward"]
        metric = common.metric_term(
            (state["G1"], state["G2"], state["G3"]), self.reference, r["metric_weights"]
        )
        excess = force / params["crush_force"] - 1.0
        excess = excess * (excess > 0)
        terms = {
            "metric": metric,
            "survival": r["survival"] * survived,
            "time_cost": r["time_cost"] * preload,
            "crush_cost": r["crush_cost"] * excess * excess,
        }
        terms["reward"] = (
            terms["metric"] + terms["survival"] - terms["time_cost"] - terms["crush_cost"]
        )
        return terms

    def outcome(self, params: dict, preload, offset, force, xp=NUMPY) -> dict:
        """Return one realized episode: grasp, survival of the drawn perturbation, reward terms."""
        decision = {"state": {}, "preload": preload, "offset": offset, "force": force}
        return self.score(params, decision, self.measure(params, decision, xp), xp)[4]

    def expected_reward(
        self, params: dict, preload, offset, force, score_dropped=False
    ) -> np.ndarray:
        """Return expected reward over the perturbation (direction and magnitude) for given actions.

        ``params`` holds one episode's observed quantities (scalars); the actions broadcast.
        """
        n_dir = self.config["perturbation"]["directions"]
        psi = (2.0 * np.pi / n_dir) * np.arange(n_dir)
        preload, offset, force = (
            np.asarray(v, dtype=float)[..., None] for v in (preload, offset, force)
        )
        state = self.evaluate(params, preload, offset, force, NUMPY, psi, score_dropped)
        prob = common.survival_probability(
            state["survival_low"],
            state["survival_high"],
            params["max_force"],
            self.config["perturbation"]["spread"],
        )
        terms = self.reward_terms(params, state, preload, force, prob.mean(axis=-1, keepdims=True))
        return terms["reward"][..., 0]


SPEC = TaskSpec(
    name="preload",
    title="Preload",
    task=PreloadTask,
    module="visco_gym",
    scene="visco_gym.sim.preload_scene:PreloadScene",
    frame="visco_gym.envs.schematic:preload_schematic",
    reference="visco_gym.policies.preload:optimum",
    baselines="visco_gym.policies.preload:baselines",
    best_heuristic="greedy",
    plot_actions="visco_gym.policies.preload:plot_actions",
    episode_keys=("G1", "G2", "G3", "preload", "offset", "force"),
    evaluation_episodes=200,
    description="""
A two-finger parallel gripper grasps an object with flat-ish sides (paper §III-B): close to
the grasp force at a contact offset with the object supported, preload, lift, hold for the
episode's hold time, then a perturbation test of random direction and magnitude. A longer
preload stiffens the lifted grasp at a cost per second; a larger force holds the weight by
friction but can crush the object. Config: ``configs/envs/preload.yaml``; docs/envs.md.
""",
    observation="""
``Box(-1, 1, (8,), float32)``: the episode's drawn quantities, normalized: gamma (log), hold
time, P_max, half width, mass, friction, side curvature, crush force.
""",
    action="""
``Box(-1, 1, (3,), float32)``: preload ``t_p``, offset ``X``, force ``F_n``, mapped linearly onto
``action.preload``, ``action.offset``, ``action.force``. Out of bounds is clipped and flagged in
``info["action_clipped"]``; NaN or inf is a ValueError.
""",
    rewards="""
``metric + survival - time_cost - crush_cost``: ``sum_i w_i G_i / G_i_ref`` at the test, ``w_s``
if the perturbation is survived, ``c_t t_p``, ``c_c max(0, F_n / F_crush - 1)^2``; every term in
``info``. A grasp that cannot carry the weight drops the object at the lift and scores no metric.
""",
    episode_end="One step: the episode terminates after its single decision.",
    version_history="v0: initial version (visco-gym 0.1).",
)
