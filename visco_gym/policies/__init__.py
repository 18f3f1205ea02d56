"""Policies for evaluation: the analytic optimum, heuristic baselines, random actions.

Every policy has ``reset(env, obs, info)`` at an episode's start (``env`` the unwrapped
environment, ``info["task"]`` the episode's drawn quantities, which every environment reports)
and ``act(obs) -> action in [-1, 1]^d``. The heuristics and the optimum plan from the task
definition (``env.task``), so they run unchanged in an analytic twin and in its simulated
environment. What a task offers is in its record (:class:`~visco_gym.tasks.base.TaskSpec`):
``reference`` (the optimum) and ``baselines``; :func:`baselines` looks them up.

The Preload heuristics are in :mod:`visco_gym.policies.preload`, the Regrasp ones in
:mod:`visco_gym.policies.regrasp`.
"""

from __future__ import annotations

import numpy as np


class Policy:
    """A policy: :meth:`reset` at each episode's start, :meth:`act` at each step."""

    name = "policy"

    def __getattr__(self, name: str):
        """Say to call :meth:`reset` first when an episode's attribute is missing.

        Python calls this only for an attribute not set (the episode's, before the first
        reset): it costs nothing once the attributes exist.
        """
        if name in ("task", "params", "_plan"):
            raise RuntimeError(
                f"{type(self).__name__}: call reset(env, obs, info) at the episode's start, "
                "before act()"
            )
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def reset(self, env, obs, info) -> None:
        """Take the episode: the task of ``env`` (unwrapped) and ``info["task"]``."""
        self.task = env.task
        self.params = info["task"]

    def act(self, obs) -> np.ndarray:
        """Return the action for an observation, in [-1, 1]^d."""
        raise NotImplementedError


class PlannedPolicy(Policy):
    """A policy that makes a plan of the episode at its start (:meth:`plan`) and plays it."""

    def plan(self, env, info):
        """Return the episode's plan (``env`` unwrapped, ``info`` of the reset)."""
        raise NotImplementedError

    def reset(self, env, obs, info) -> None:
        """Take the episode and make its plan."""
        super().reset(env, obs, info)
        self._plan = self.plan(env, info)


class RandomPolicy(Policy):
    """Uniform random actions, seeded."""

    name = "random"

    def __init__(self, seed: int = 0):
        self.rng = np.random.default_rng(seed)

    def act(self, obs) -> np.ndarray:
        """Return a uniform action in the task's action box."""
        return self.rng.uniform(-1, 1, self.task.action_space.shape).astype(np.float32)


class OptimalPolicy(Policy):
    """The analytic optimum of the episode: the plan of the task record's ``reference``."""

    name = "optimum"

    def reset(self, env, obs, info) -> None:
        """Plan the episode with the task's analytic reference."""
        super().reset(env, obs, info)
        self._plan = env.task_spec.part("reference")(self.task, self.params)

    def act(self, obs) -> np.ndarray:
        """Return the optimal action."""
        return np.asarray(self._plan(obs), dtype=np.float32)


def baselines(env, seed: int = 0) -> list[Policy]:
    """Return the random policy, the task's heuristic baselines and its optimum.

    Parameters
    ----------
    env : gymnasium.Env
        An environment of the task (wrapped or not); its record gives the baselines.
    seed : int
        Seed of the random policy.
    """
    spec = env.unwrapped.task_spec
    heuristics = spec.part("baselines")(env.unwrapped.task, seed)
    return [RandomPolicy(seed), *heuristics, OptimalPolicy()]


__all__ = ["OptimalPolicy", "PlannedPolicy", "Policy", "RandomPolicy", "baselines"]
