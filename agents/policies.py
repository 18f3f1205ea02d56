"""Policies for evaluation: the learned one, and the baselines of :mod:`visco_gym.policies`.

The heuristic baselines and the optimum live with the tasks (each task's record names them,
:class:`~visco_gym.tasks.base.TaskSpec`); this module adds :class:`LearnedPolicy` (an SB3 model)
and keeps the names agents used before 0.2.
"""

from __future__ import annotations

import numpy as np

from visco_gym.policies import OptimalPolicy, Policy, RandomPolicy
from visco_gym.policies import baselines as _baselines
from visco_gym.policies.preload import FixedPreload, GreedyPreload
from visco_gym.policies.regrasp import GreedyRegrasp, NeverRegrasp, SymmetricRegrasp


class LearnedPolicy(Policy):
    """An SB3 model (deterministic), with its VecNormalize observation statistics if any.

    A recurrent model (sb3-contrib's RecurrentPPO) carries its LSTM state through the episode
    and starts each episode from a fresh one.
    """

    def __init__(self, model, normalization=None, name: str = "learned"):
        self.model, self.normalization, self.name = model, normalization, name
        self._state, self._start = None, np.ones((1,), dtype=bool)

    def reset(self, env, obs, info) -> None:
        """Start an episode (a recurrent model forgets the last one)."""
        super().reset(env, obs, info)
        self._state, self._start = None, np.ones((1,), dtype=bool)

    def act(self, obs) -> np.ndarray:
        """Return the model's deterministic action."""
        x = np.asarray(obs, dtype=np.float32)
        if self.normalization is not None:
            x = self.normalization.normalize_obs(x)
        action, self._state = self.model.predict(
            x, state=self._state, episode_start=self._start, deterministic=True
        )
        self._start = np.zeros((1,), dtype=bool)
        return np.asarray(action, dtype=np.float32)


def baselines(env, seed: int = 0) -> list[Policy]:
    """Return the random policy, the task's heuristic baselines and its optimum.

    ``env`` is an environment of the task (its record names the baselines); a task object is
    taken too, as before 0.2, and its record found by its class.
    """
    if hasattr(env, "unwrapped"):
        return _baselines(env, seed)
    from visco_gym.registration import TASKS

    spec = next(s for s in TASKS.values() if s.task_class is type(env))
    return [RandomPolicy(seed), *spec.part("baselines")(env, seed), OptimalPolicy()]


__all__ = [
    "FixedPreload",
    "GreedyPreload",
    "GreedyRegrasp",
    "LearnedPolicy",
    "NeverRegrasp",
    "OptimalPolicy",
    "Policy",
    "RandomPolicy",
    "SymmetricRegrasp",
    "baselines",
]
