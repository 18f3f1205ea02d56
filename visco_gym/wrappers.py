"""Training-time wrappers (evaluation always uses the environment's own reward).

:class:`ExpectedSuccess` does the same for the tactile tasks: at the placement or insertion the
realized success (0 or ``w_s``, drawn by the realized load or press) is replaced by
``info["expected_success"]``, its expectation for the episode's (hidden) material. The policy
still sees only its observations; the expectation is a training signal, never an input.
:class:`ShapedInsertion` (Tactile Regrasp's ``"shaped"``) also takes off the correction's
distance from the best correction for the true material, a gradient toward it everywhere.

:class:`TeacherLabels` adds to every observation's ``info`` the action of the task's privileged
teacher (it knows the hidden quantities) and the weight of imitating each entry: the labels of
imitation training (``algorithm: dagger``); it changes neither the reward nor the observation.

:class:`ExpectedSurvival` replaces, at the perturbation test of an analytic Regrasp episode,
the drawn survival outcome (0 or ``w_s``) by its expectation over the perturbation's
directions and magnitudes, which the model gives exactly. The expected return of every policy
is unchanged, so is the optimal policy, but the return's variance falls a lot: the survival
term is the noisiest part of the reward (a Bernoulli outcome worth about as much as all the
metric terms together). The Regrasp record offers it as the training reward ``"expected"``.
"""

from __future__ import annotations

import gymnasium as gym

from .optimum.regrasp import expected_test_reward
from .tasks.base import resolve_reference
from .tasks.regrasp import RegraspTask
from .tasks.tactile_regrasp import TactileRegraspTask


def _analytic(base) -> bool:
    """Whether an unwrapped environment is an analytic task environment (not simulated)."""
    return getattr(base, "task_spec", None) is not None and not base.simulated


def _require(env, admitted: bool, reward: str, needs: str) -> None:
    """Raise the error of a training reward given an environment it does not apply to."""
    if not admitted:
        raise ValueError(
            f"training_reward {reward!r} needs {needs}, got {type(env.unwrapped).__name__}"
        )


class ExpectedSurvival(gym.Wrapper):
    """Analytic Regrasp only: survival reward at the test replaced by its expectation."""

    def __init__(self, env):
        super().__init__(env)
        base = env.unwrapped
        regrasp = isinstance(getattr(base, "task", None), RegraspTask) and not base.simulated
        _require(env, regrasp, "expected", "visco_gym/RegraspAnalytic-v0")

    def step(self, action):
        """Step, then replace a test's drawn survival reward by its expectation."""
        base = self.env.unwrapped
        params = base.params
        obs, reward, terminated, truncated, info = self.env.step(action)
        if info.get("perturbed"):
            task = base.task
            moving = base.state["move_left"] > 0  # a test during a move meets the eased grasp
            fraction = task.config["regrasp"]["hold_fraction"] if moving else 1.0
            test = expected_test_reward(
                task, params, info["t_n"], info["t_t"], info["theta"], fraction
            )
            reward = reward - info["survival"] + float(test["survival"])
        return obs, reward, terminated, truncated, info


class ExpectedSuccess(gym.Wrapper):
    """A task reporting ``info["expected_success"]``: its realized success replaced by it.

    For the tactile tasks (analytic): the expected return of every policy is unchanged, so is
    the optimal policy; the variance of the return falls by the Bernoulli outcome of the
    placement or insertion.
    """

    def __init__(self, env):
        super().__init__(env)
        base = env.unwrapped
        # a task reports the expectation where its record offers this reward (elsewhere the
        # wrapper would silently change nothing)
        offered = _analytic(base) and any(
            isinstance(cls, type) and issubclass(cls, ExpectedSuccess)
            for cls in map(resolve_reference, base.task_spec.training_rewards.values())
        )
        _require(env, offered, "expected", "an analytic task environment reporting it")

    def step(self, action):
        """Step, then replace the realized success by its expectation where it is reported."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        if "expected_success" in info:
            reward = reward - float(info["success"]) + float(info["expected_success"])
        return obs, reward, terminated, truncated, info


class ShapedInsertion(ExpectedSuccess):
    """Tactile Regrasp: the expected success plus a dense pull toward the right correction.

    The insertion succeeds only when the correction lands within the fixture's clearance
    (0.15 mm per axis by default) of the object's displacement in the hand, out of a range of
    +-3 mm: the expected success is flat (zero) almost everywhere in the correction, so a policy
    that explores its corrections at random finds no gradient toward the right one. This
    training reward adds ``-weight * (|c_x - c_x*| + |c_z - c_z*|) / scale`` at the insertion,
    where ``c*`` is the best correction for the episode's true material at the decided angle
    and ages (:meth:`~visco_gym.tasks.tactile_regrasp.TactileRegraspTask.best_correction`), so
    the error of the predicted drift is penalized everywhere. A training signal only, like the
    expectation: the policy sees only its observations; evaluations use the environment's reward.
    """

    weight = 1.0  # the reward lost per ``scale`` of correction error (a success is 1)
    scale = 1e-3  # m

    def __init__(self, env):
        super().__init__(env)
        tactile_regrasp = isinstance(env.unwrapped.task, TactileRegraspTask)
        _require(env, tactile_regrasp, "shaped", "visco_gym/TactileRegraspAnalytic-v0")

    def step(self, action):
        """Step; at the insertion, add the correction's distance from the best one."""
        base = self.env.unwrapped
        params = base.params
        obs, reward, terminated, truncated, info = super().step(action)
        if terminated and info["lifted"]:
            task, state = base.task, base.state
            terms = task.plan_terms(params, state["theta_index"], state["preload"], state["held"])
            best_x, best_z = task.best_correction(terms)
            error = abs(info["correction_x"] - float(best_x)) + abs(
                info["correction_z"] - float(best_z)
            )
            info["correction_error"] = error
            reward = reward - self.weight * error / self.scale
        return obs, reward, terminated, truncated, info


class TeacherLabels(gym.Wrapper):
    """Labels of the task's privileged teacher in ``info`` at the reset and after every step.

    ``info["teacher_action"]`` is the action the teacher (the task record's ``teacher``, for
    example :func:`visco_gym.policies.tactile_regrasp.teacher`) takes in the state the returned
    observation shows, ``info["teacher_weight"]`` the weight of imitating each of its entries
    (0 where the entry does nothing there). After the episode's last step there is no decision
    left: no labels. The teacher reads the true hidden quantities: labels are a training signal
    only, never an input of the policy.
    """

    def __init__(self, env):
        super().__init__(env)
        base = env.unwrapped
        if not (_analytic(base) and base.task_spec.teacher is not None):
            raise ValueError(
                "algorithm 'dagger' needs an analytic task environment whose record has a "
                f"teacher, got {type(base).__name__}"
            )
        self._teacher = resolve_reference(base.task_spec.teacher)

    def _label(self, info: dict) -> dict:
        base = self.env.unwrapped
        action, weight = self._teacher(base.task, base.params, base.state)
        info["teacher_action"], info["teacher_weight"] = action, weight
        return info

    def reset(self, **kwargs):
        """Reset; label the first decision."""
        obs, info = self.env.reset(**kwargs)
        return obs, self._label(info)

    def step(self, action):
        """Step; label the next decision (none after the last step)."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not (terminated or truncated):
            info = self._label(info)
        return obs, reward, terminated, truncated, info
