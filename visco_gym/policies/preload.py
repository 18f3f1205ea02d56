"""Preload heuristics: offset 0 (the centre of mass), the largest force that does not crush.

- ``no-preload``: lift at once; ``longest-preload``: the longest preload allowed;
- ``greedy``: lift at once with the offset and force that are best for the contact as it is
  now (no preload): the myopic choice.
"""

from __future__ import annotations

import numpy as np

from ..model.backend import SCALAR
from ..tasks import common
from ..tasks.preload import PreloadTask
from . import Policy


def _preload_unit(task: PreloadTask, preload: float, offset: float, force: float) -> np.ndarray:
    """Return the normalized action of a physical ``(t_p, X, F_n)``."""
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
        """Return the fixed preload at offset 0 and the largest safe force."""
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
        """Return no preload, and the best offset and force on a grid."""
        offsets = np.linspace(-1, 1, 41)[:, None]
        forces = np.linspace(-1, 1, 57)[None, :]
        preload, offset, force = self.task.decode((-1.0, offsets, forces))
        values = self.task.expected_reward(self.params, preload, offset, force)
        i, j = np.unravel_index(np.argmax(values), values.shape)
        return np.array([-1.0, offsets[i, 0], forces[0, j]], dtype=np.float32)


def baselines(task: PreloadTask, seed: int = 0) -> list[Policy]:
    """Return the Preload heuristics."""
    return [FixedPreload("no-preload", 0.0), FixedPreload("longest-preload", None), GreedyPreload()]


def optimum(task: PreloadTask, params: dict):
    """Return the optimal plan of an episode: its one best action, whatever is observed."""
    from ..optimum import optimal_preload

    action = np.asarray(optimal_preload(task, params).action, np.float32)
    return lambda obs: action


def plot_actions(results: dict, out) -> None:
    """Plot the learned against the optimal preload, offset and force, task by task."""
    import matplotlib.pyplot as plt

    learned, best = results["learned"], results["optimum"]
    fig, axes = plt.subplots(1, 3, figsize=(10, 3.2))
    for ax, key, unit in zip(axes, ("preload", "offset", "force"), ("s", "m", "N"), strict=True):
        x = [e[key] for e in best]
        y = [e[key] for e in learned]
        ax.scatter(x, y, s=8)
        lims = [min(x + y), max(x + y)]
        ax.plot(lims, lims, color="grey", lw=0.8)
        ax.set_xlabel(f"optimal {key} [{unit}]")
        ax.set_ylabel(f"learned {key} [{unit}]")
    fig.tight_layout()
    fig.savefig(out / "actions.png", dpi=120)
    plt.close(fig)
