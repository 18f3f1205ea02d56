"""Policies for evaluation: learned, heuristic baselines and the analytic optimum.

Every policy has ``reset(env, obs, info)`` at an episode's start (``env`` the unwrapped
environment, ``info["task"]`` the episode's drawn quantities, which every environment reports)
and ``act(obs) -> action in [-1, 1]^d``. The heuristics and the optimum plan from the task
definition (``env.task``), so they run unchanged in an analytic twin and in its PyBullet
environment.

Preload heuristics choose the offset 0 (the centre of mass) and the largest force that does
not crush the object; they differ in the preload:

- ``no-preload``: lift at once; ``longest-preload``: the longest preload allowed;
- ``greedy``: lift at once with the offset and force that are best for the contact as it is
  now (no preload): the myopic choice.

Regrasp heuristics:

- ``symmetric``: the paper's symmetric grasp, theta = pi/3, never regrasp, lift at once;
- ``never-regrasp``: the best policy that never regrasps (the dynamic programme restricted to
  lifting times, :attr:`~visco_gym.optimum.regrasp.RegraspSolution.never_regrasp_lift_step`);
- ``greedy``: before the lift, move to the angle that is best for the current contact ages,
  lift once there; then keep.

``random`` (seeded) and ``optimum`` (:func:`~visco_gym.optimum.optimal_preload`,
:func:`~visco_gym.optimum.solve_regrasp`) serve both tasks.
"""

from __future__ import annotations

import math

import numpy as np

from visco_gym.model._backend import SCALAR
from visco_gym.optimum import optimal_preload, solve_regrasp
from visco_gym.optimum.regrasp import decode_state, expected_test_reward
from visco_gym.tasks import common
from visco_gym.tasks.preload import PreloadTask
from visco_gym.tasks.regrasp import KEEP, LIFT, REGRASP


class Policy:
    name = "policy"

    def reset(self, env, obs, info) -> None:
        self.task = env.task
        self.params = info["task"]

    def act(self, obs) -> np.ndarray:
        raise NotImplementedError


class RandomPolicy(Policy):
    name = "random"

    def __init__(self, seed: int = 0):
        self.rng = np.random.default_rng(seed)

    def act(self, obs) -> np.ndarray:
        return self.rng.uniform(-1, 1, self.task.action_space.shape).astype(np.float32)


# --- Preload ----------------------------------------------------------------------------------


def _preload_unit(task: PreloadTask, preload: float, offset: float, force: float) -> np.ndarray:
    bounds = task.action_bounds
    values = (preload, offset, force)
    return np.array(
        [common.to_unit(v, b, xp=SCALAR) for v, b in zip(values, bounds, strict=True)],
        dtype=np.float32,
    )


class FixedPreload(Policy):
    """Preload ``preload`` s (None: the longest allowed), offset 0, largest safe force."""

    def __init__(self, name: str, preload: float | None):
        self.name, self.preload = name, preload

    def act(self, obs) -> np.ndarray:
        low, high = self.task.action_bounds[0]
        preload = high if self.preload is None else min(max(self.preload, low), high)
        f_low, f_high = self.task.action_bounds[2]
        force = min(max(self.params["crush_force"], f_low), f_high)
        o_low, o_high = self.task.action_bounds[1]
        return _preload_unit(self.task, preload, min(max(0.0, o_low), o_high), force)


class GreedyPreload(Policy):
    """No preload; the offset and force that maximize the expected reward now."""

    name = "greedy"

    def act(self, obs) -> np.ndarray:
        offsets = np.linspace(-1, 1, 41)[:, None]
        forces = np.linspace(-1, 1, 57)[None, :]
        preload, offset, force = self.task.decode((-1.0, offsets, forces))
        values = self.task.expected_reward(self.params, preload, offset, force)
        i, j = np.unravel_index(np.argmax(values), values.shape)
        return np.array([-1.0, offsets[i, 0], forces[0, j]], dtype=np.float32)


# --- Regrasp ----------------------------------------------------------------------------------


class SymmetricRegrasp(Policy):
    """The paper's symmetric grasp (the grid angle nearest pi/3), never regrasp, lift at once."""

    name = "symmetric"

    def act(self, obs) -> np.ndarray:
        step, lifted, _, index, moving = decode_state(self.task, obs)
        target = int(np.argmin(np.abs(self.task.thetas - math.pi / 3)))
        if moving or lifted:
            return self.task.unit_action(KEEP, index)
        if index != target and step == 0:
            return self.task.unit_action(REGRASP, target)
        return self.task.unit_action(LIFT, index)


class NeverRegrasp(Policy):
    """The best policy that never regrasps: lift at the dynamic programme's best step."""

    name = "never-regrasp"

    def reset(self, env, obs, info) -> None:
        super().reset(env, obs, info)
        self.lift_step = solve_regrasp(self.task, self.params).never_regrasp_lift_step

    def act(self, obs) -> np.ndarray:
        step, lifted, _, index, _ = decode_state(self.task, obs)
        lift = not lifted and step >= self.lift_step
        return self.task.unit_action(LIFT if lift else KEEP, index)


class GreedyRegrasp(Policy):
    """Before the lift, move to the angle best for the current ages; lift once there.

    "Best" is the expected test reward (metrics and survival probability over the
    perturbation's directions and magnitudes) of the full grasp at the current contact ages,
    as if the test came now: the myopic choice, blind to how the ages will drift.
    """

    name = "greedy"

    def act(self, obs) -> np.ndarray:
        task = self.task
        step, lifted, _, index, moving = decode_state(task, obs)
        if moving or lifted:
            return task.unit_action(KEEP, index)
        now = expected_test_reward(task, self.params, step * task.dt, 0.0, task.thetas, 1.0)
        best = int(np.argmax(now["reward"]))
        if best != index:
            return task.unit_action(REGRASP, best)
        return task.unit_action(LIFT, index)


class OptimalPolicy(Policy):
    """The analytic optimum of the episode: the global search (Preload), the DP (Regrasp)."""

    name = "optimum"

    def reset(self, env, obs, info) -> None:
        super().reset(env, obs, info)
        if isinstance(self.task, PreloadTask):
            action = np.asarray(optimal_preload(self.task, self.params).action, np.float32)
            self._plan = lambda obs: action
        else:
            self._plan = solve_regrasp(self.task, self.params)

    def act(self, obs) -> np.ndarray:
        return np.asarray(self._plan(obs), dtype=np.float32)


class LearnedPolicy(Policy):
    """An SB3 model (deterministic), with its VecNormalize observation statistics if any."""

    def __init__(self, model, normalization=None, name: str = "learned"):
        self.model, self.normalization, self.name = model, normalization, name

    def act(self, obs) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)
        if self.normalization is not None:
            x = self.normalization.normalize_obs(x)
        action, _ = self.model.predict(x, deterministic=True)
        return np.asarray(action, dtype=np.float32)


def baselines(task, seed: int = 0) -> list[Policy]:
    """The heuristic baselines and the optimum of a task (Preload or Regrasp)."""
    if isinstance(task, PreloadTask):
        return [
            RandomPolicy(seed),
            FixedPreload("no-preload", 0.0),
            FixedPreload("longest-preload", None),
            GreedyPreload(),
            OptimalPolicy(),
        ]
    return [
        RandomPolicy(seed),
        SymmetricRegrasp(),
        NeverRegrasp(),
        GreedyRegrasp(),
        OptimalPolicy(),
    ]
