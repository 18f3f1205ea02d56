"""The analytic optimum of the Preload task: the action maximizing the expected reward.

For one episode (its observed quantities known) the expected reward over the perturbation
(direction and magnitude) is a deterministic function of the action
(:meth:`~visco_gym.tasks.preload.PreloadTask.expected_reward`). :func:`optimal_preload` finds
its global maximum in two stages:

1. a grid over the normalized action box [-1, 1]^3, fine enough that the largest finite
   differences on it bound the error: within a grid cell the reward exceeds the best corner by
   at most ``sum_d L_d h_d / 2`` if it is Lipschitz there with constants ``L_d``, estimated as
   twice the steepest difference along axis d on the cell's edges (spacing ``h_d``); the
   largest such ceiling over the cells bounds the true maximum. The reward jumps down where a
   weaker grasp drops the object, so the ceiling is taken over its smooth upper envelope
   (dropped grasps scored as if held);
2. a bounded local refinement (``scipy.optimize.minimize``, L-BFGS-B) from the best grid nodes,
   its forward-difference gradient evaluated in one batch per point
   (:func:`~visco_gym.optimum._differences.batched_forward_differences`).

The result carries the action, its expected reward and that bound on the remaining gap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from ..tasks.preload import ACTIONS, PreloadTask
from ._differences import batched_forward_differences


@dataclass(frozen=True)
class PreloadOptimum:
    """The best action of one Preload episode."""

    action: np.ndarray  # normalized, in [-1, 1]^3 (what the environment takes)
    physical: dict  # {"preload": s, "offset": m, "force": N}
    value: float  # expected reward of ``action``
    bound: float  # upper bound on (true maximum - value), from the grid's Lipschitz estimate
    grid_value: float  # best expected reward on the grid


def _expected(task: PreloadTask, params: dict, unit: np.ndarray, score_dropped=False) -> np.ndarray:
    physical = task.decode(tuple(np.moveaxis(unit, -1, 0)))
    return task.expected_reward(params, *physical, score_dropped=score_dropped)


FD_STEP = 1e-6  # forward-difference step of the refinement's gradient (normalized action)


def _grid_ceiling(values: np.ndarray, spacing: np.ndarray) -> float:
    """Estimated upper bound of the function over the box from its values on a regular grid.

    Per grid cell: the best corner plus ``sum_d L_d h_d / 2``, with ``L_d`` twice the steepest
    finite difference along axis d on the cell's edges (a local Lipschitz estimate).
    """
    cell_max = values
    for d in range(values.ndim):
        cell_max = np.maximum(
            np.take(cell_max, range(values.shape[d] - 1), d),
            np.take(cell_max, range(1, values.shape[d]), d),
        )
    slack = np.zeros(cell_max.shape)
    for d in range(values.ndim):
        steep = np.abs(np.diff(values, axis=d))  # edges along d: shape n_d - 1 on axis d
        for other in range(values.ndim):
            if other != d:
                n = steep.shape[other]
                steep = np.maximum(
                    np.take(steep, range(n - 1), other), np.take(steep, range(1, n), other)
                )
        slack += 2.0 * steep / spacing[d] * spacing[d] / 2.0
    return float((cell_max + slack).max())


def optimal_preload(
    task: PreloadTask,
    params: dict,
    grid: tuple[int, int, int] = (41, 9, 15),
    refine: int = 3,
) -> PreloadOptimum:
    """Return the action maximizing the expected reward of one Preload episode.

    Parameters
    ----------
    task : PreloadTask
        The task definition (``env.unwrapped.task``).
    params : dict
        The episode's quantities, e.g. ``info["task"]`` from ``reset`` (only the observed ones
        matter; the realized perturbation is averaged out).
    grid : three ints
        Grid nodes along (preload, offset, force); each >= 2.
    refine : int
        Number of best grid nodes to refine locally (0: grid only).
    """
    if len(grid) != 3 or any(int(n) != n or n < 2 for n in grid):
        raise ValueError(f"grid must be three integers >= 2, got {grid!r}")
    if int(refine) != refine or refine < 0:
        raise ValueError(f"refine must be a non-negative integer, got {refine!r}")
    params = {k: float(v) for k, v in params.items()}
    axes = [np.linspace(-1.0, 1.0, int(n)) for n in grid]
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    values = _expected(task, params, mesh)
    # The reward jumps where a weaker grasp drops the object (no metric left). Scoring dropped
    # grasps too gives an upper envelope that is smooth in the action: its ceiling bounds both.
    envelope = _expected(task, params, mesh, score_dropped=True)
    ceiling = _grid_ceiling(envelope, np.array([ax[1] - ax[0] for ax in axes]))
    grid_max = float(values.max())

    best_action, best_value = mesh[np.unravel_index(np.argmax(values), values.shape)], grid_max
    # the gradient's forward differences in one batch (scipy's would call the reward 4 times)
    loss = batched_forward_differences(lambda a: -_expected(task, params, a), -1.0, 1.0, FD_STEP)
    for flat in np.argsort(values, axis=None)[::-1][: int(refine)]:
        res = minimize(
            loss,
            mesh[np.unravel_index(flat, values.shape)],
            jac=True,
            method="L-BFGS-B",
            bounds=[(-1.0, 1.0)] * 3,
        )
        if -res.fun > best_value:
            best_action, best_value = np.clip(res.x, -1.0, 1.0), float(-res.fun)
    physical = dict(zip(ACTIONS, (float(v) for v in task.decode(tuple(best_action))), strict=True))
    return PreloadOptimum(
        action=best_action.astype(np.float32),
        physical=physical,
        value=float(_expected(task, params, best_action)),
        bound=max(0.0, ceiling - best_value),
        grid_value=grid_max,
    )
