"""A test-only task defined through the documented path (docs/custom_task.md): this module and
:mod:`tests.custom_task.press_scene`, and one record, registered here.

**Press**: one viscoelastic fingertip presses a rigid plate with the force ``F`` and holds it for
a chosen time ``t_h``; then a twist is applied. Creep under the held force enlarges the contact
(``a = a_0 / sqrt(g(t_h))``, Eq. 14), so the torsional stiffness ``K_m = 16/3 a^3 S(0)`` (twist
load fresh, ``t_m = 0``) grows as ``g(t_h)^(-3/2)``; holding costs ``c_t`` per second. Reward
``w K_m(t_h) / K_m(0) - c_t t_h``: an interior optimum that depends on the pad's viscosity
coefficient gamma, which the policy observes.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

import visco_gym
from visco_gym.model import Material
from visco_gym.model.backend import NUMPY, SCALAR
from visco_gym.model.contact import contact_radius_from_g, stiffness_from_contact_radius
from visco_gym.policies import Policy
from visco_gym.tasks import common
from visco_gym.tasks.base import Task, TaskSpec
from visco_gym.tasks.config import Param

SCHEMA = {
    "material": common.material_param("fingertip material"),
    "creep": common.CREEP,
    "fingertip_radius": common.FINGERTIP_RADIUS,
    "gamma": common.gamma_param("viscosity coefficient of the pad per episode (Eq. 11)"),
    "force": Param("float", 5.0, "pressing force F", "N", 0.1, 100.0),
    "max_hold": Param("float", 20.0, "longest hold", "s", 0.1, 1e3),
    "reward": {
        "weight": Param("float", 1.0, "w, weight of K_m(t_h) / K_m(0)", "", 0.0, 1e3),
        "time_cost": Param("float", 0.3, "c_t, cost per second held", "1/s", 0.0, 1e3),
    },
    "timing": common.simulation_timing_schema(),
}


class PressTask(Task):
    """One fingertip pressing a plate: how long to hold before the twist."""

    name = "press"
    schema = SCHEMA
    random_slots = 1

    def __init__(self, config=None, **overrides):
        super().__init__(config, **overrides)
        self.material = Material.from_dict(self.config["material"])
        self.creep = self.config["creep"]
        self.observed = common.resolve_observed(self.config, (("gamma", ("gamma",), True),))
        self.observation_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        fresh = self.stiffness(self.config["force"], 0.0, 1.0, SCALAR)
        self.reference = fresh  # K_n, K_t, K_m of the fresh contact

    def sample(self, u) -> dict:
        """Draw gamma."""
        return common.draw_observed(self.observed, u)

    def initial_state(self, params: dict, xp=NUMPY) -> dict:
        """Return the empty state: one decision per episode."""
        return {}

    def observe_episode(self, params: dict, xp=NUMPY) -> list:
        """Return gamma, normalized."""
        return common.observe_quantities(self.observed, params, xp)

    def decide(self, params: dict, state: dict, unit_action, xp=NUMPY) -> dict:
        """Return the hold time of the action."""
        return {
            "state": state,
            "hold": common.from_unit(unit_action[0], (0.0, self.config["max_hold"])),
        }

    def stiffness(self, force, hold, gamma, xp=NUMPY):
        """Return ``(K_n, K_t, K_m)`` after ``hold`` s under ``force`` N, twist and shear fresh."""
        m = self.material
        g_n = m.g_kernel(hold / gamma, self.creep, xp)
        a = contact_radius_from_g(m, self.creep, force, self.config["fingertip_radius"], g_n, xp)
        return stiffness_from_contact_radius(m, self.creep, a, g_n, 1.0, 1.0)

    def measure(self, params: dict, decision: dict, xp=NUMPY) -> dict:
        """Return the contact's stiffness after the hold (the model's closed form)."""
        k_n, k_t, k_m = self.stiffness(self.config["force"], decision["hold"], params["gamma"], xp)
        return {"G1": k_n, "G2": k_t, "G3": k_m, "dropped": False, "survived": True}

    def score(self, params: dict, decision: dict, measured: dict, xp=NUMPY):
        """Return the reward ``w K_m / K_m(0) - c_t t_h``; the episode ends."""
        r = self.config["reward"]
        info = dict(measured)
        info["metric"] = r["weight"] * measured["G3"] / self.reference[2]
        info["time_cost"] = r["time_cost"] * decision["hold"]
        info["reward"] = info["metric"] - info["time_cost"]
        info["hold"] = decision["hold"]
        return decision["state"], info["reward"], True, False, info

    def contact_law(self, params: dict):
        """Return the pad's law: stiffness at the measured force and the normal age."""

        def law(forces, t_n, t_t):
            return self.stiffness(np.asarray(forces, float), t_n, params["gamma"], NUMPY)

        return law


# --- references and baselines ---------------------------------------------------------------------


def optimum(task: PressTask, params: dict):
    """Return the best hold by brute force over 2001 hold times (the reward is deterministic)."""
    units = np.linspace(-1.0, 1.0, 2001)
    decision = task.decide(params, {}, (units,), NUMPY)
    reward = task.score(params, decision, task.measure(params, decision, NUMPY), NUMPY)[1]
    best = np.array([units[int(np.argmax(reward))]], dtype=np.float32)
    return lambda obs: best


class FixedHold(Policy):
    """Hold a fixed fraction of the longest hold."""

    def __init__(self, name: str, unit: float):
        self.name, self.unit = name, unit

    def act(self, obs) -> np.ndarray:
        """Return the fixed hold."""
        return np.array([self.unit], dtype=np.float32)


def baselines(task: PressTask, seed: int = 0) -> list:
    """Return the two fixed holds."""
    return [FixedHold("no-hold", -1.0), FixedHold("longest-hold", 1.0)]


SPEC = TaskSpec(
    name="press",
    title="Press",
    task=PressTask,
    module=__name__,
    scene="tests.custom_task.press_scene:PressScene",
    reference=optimum,
    baselines=baselines,
    best_heuristic="no-hold",
    episode_keys=("G1", "G2", "G3", "hold"),
    evaluation_episodes=20,
    description="One fingertip presses a plate and holds before a twist (a test-only task).",
    observation="``Box(-1, 1, (1,))``: gamma (log).",
    action="``Box(-1, 1, (1,))``: the hold time on [0, max_hold].",
    rewards="``w K_m(t_h) / K_m(0) - c_t t_h``.",
    episode_end="One step.",
    version_history="v0: test-only.",
    namespace="visco_test",
)

CLASSES = visco_gym.register_task(SPEC)
