"""Regrasp heuristics.

- ``symmetric``: the paper's symmetric grasp, theta = pi/3, never regrasp, lift at once;
- ``never-regrasp``: the best policy that never regrasps (the dynamic programme restricted to
  lifting times, :attr:`~visco_gym.optimum.regrasp.RegraspSolution.never_regrasp_lift_step`);
- ``greedy``: before the lift, move to the angle that is best for the current contact ages,
  lift once there; then keep.
"""

from __future__ import annotations

import math

import numpy as np

from ..optimum import solve_regrasp
from ..optimum.regrasp import decode_state, expected_test_reward
from ..tasks.regrasp import KEEP, LIFT, REGRASP, RegraspTask
from . import Policy


class SymmetricRegrasp(Policy):
    """The paper's symmetric grasp (the grid angle nearest pi/3), never regrasp, lift at once."""

    name = "symmetric"

    def act(self, obs) -> np.ndarray:
        """Return a move to the angle nearest pi/3 at the start, then lift and keep."""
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
        """Find the episode's best lifting step."""
        super().reset(env, obs, info)
        self.lift_step = solve_regrasp(self.task, self.params).never_regrasp_lift_step

    def act(self, obs) -> np.ndarray:
        """Return keep until the best lifting step, then lift."""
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
        """Return a move to the angle best now, or the lift once there."""
        task = self.task
        step, lifted, _, index, moving = decode_state(task, obs)
        if moving or lifted:
            return task.unit_action(KEEP, index)
        now = expected_test_reward(task, self.params, step * task.dt, 0.0, task.thetas, 1.0)
        best = int(np.argmax(now["reward"]))
        if best != index:
            return task.unit_action(REGRASP, best)
        return task.unit_action(LIFT, index)


def baselines(task: RegraspTask, seed: int = 0) -> list[Policy]:
    """Return the Regrasp heuristics."""
    return [SymmetricRegrasp(), NeverRegrasp(), GreedyRegrasp()]


def optimum(task: RegraspTask, params: dict):
    """Return the optimal plan of an episode: the dynamic programme's policy."""
    return solve_regrasp(task, params)


def plot_actions(results: dict, out) -> None:
    """Plot the learned and the optimal theta trajectories of the first tasks."""
    import matplotlib.pyplot as plt

    learned, best = results["learned"], results["optimum"]
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for i in range(min(6, len(learned))):
        colour = f"C{i}"
        ax.plot(learned[i]["thetas"], color=colour, lw=1.5, label=f"task {i} learned")
        ax.plot(best[i]["thetas"], color=colour, lw=1, ls="--")
    ax.set_xlabel("decision")
    ax.set_ylabel("theta [rad] (dashed: optimal)")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "theta.png", dpi=120)
    plt.close(fig)
