"""Training-time wrappers (evaluation always uses the environment's own reward).

:class:`ExpectedSurvival` replaces, at the perturbation test of an analytic Regrasp episode,
the drawn survival outcome (0 or ``w_s``) by its expectation over the perturbation's
directions and magnitudes, which the model gives exactly. The expected return of every policy
is unchanged, so is the optimal policy, but the return's variance falls a lot: the survival
term is the noisiest part of the reward (a Bernoulli outcome worth about as much as all the
metric terms together).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from visco_gym.model._backend import NUMPY
from visco_gym.tasks import common
from visco_gym.tasks.regrasp import RegraspTask


class ExpectedSurvival(gym.Wrapper):
    """Analytic Regrasp only: survival reward at the test replaced by its expectation."""

    def __init__(self, env):
        super().__init__(env)
        base = env.unwrapped
        if not isinstance(getattr(base, "task", None), RegraspTask) or hasattr(base, "scene"):
            raise ValueError(
                "training_reward 'expected' needs visco_gym/RegraspAnalytic-v0, got "
                f"{type(base).__name__}"
            )

    def step(self, action):
        base = self.env.unwrapped
        params = base._params
        obs, reward, terminated, truncated, info = self.env.step(action)
        if info.get("perturbed"):
            task = base.task
            cfg = task.config
            n_dir = cfg["perturbation"]["directions"]
            psi = (2.0 * np.pi / n_dir) * np.arange(n_dir)
            moving = base._state["move_left"] > 0  # a test during a move meets the eased grasp
            fraction = cfg["regrasp"]["hold_fraction"] if moving else 1.0
            grasp = task.grasp(
                params, info["t_n"], info["t_t"], info["theta"], fraction, NUMPY, direction=psi
            )
            probability = common.survival_probability(
                grasp["survival_low"],
                grasp["survival_high"],
                params["max_force"],
                cfg["perturbation"]["spread"],
            ).mean()
            expected = cfg["reward"]["survival"] * float(probability)
            reward = reward - info["survival"] + expected
        return obs, reward, terminated, truncated, info
