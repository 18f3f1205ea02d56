"""The analytic optimum of the Regrasp task by dynamic programming.

Given one episode's observed quantities, the only randomness left is the perturbation: its
delay after the lift (uniform on decision steps), direction and magnitude. Between decisions
the state is ``(step k, lifted at step L or not, grid angle i)`` (a regrasp is a macro-step with
no decisions until it ends; fingertips 2-3 are elastic, so they carry no ages). Backward
induction over k gives the exact optimal expected return and policy for the task as defined in
:mod:`visco_gym.tasks.regrasp`:

- lifted, ``j = k - L`` steps after the lift, no perturbation yet: the perturbation comes at
  the next step with hazard ``h(j + 1) = 1 / (d_max - j)`` once ``j + 1 >= d_min``; keeping
  yields ``h R(k+1) + (1 - h) V(k+1)``; a regrasp to ``i'`` crosses its move steps with the
  weakened grasp, which drops the object where it cannot hold the weight;
- before the lift: keep (``-c_t Δ``), lift, or regrasp (``-c_r`` and the time of the move);
  the lift is forced at the first free decision at or after ``max_preload``.

``R`` is the expected test reward (metric terms plus ``w_s`` times the survival probability
averaged over the directions and the uniform magnitude), computed for every (k, L, i) at once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.backend import NUMPY
from ..tasks import common
from ..tasks.regrasp import KEEP, LIFT, REGRASP, RegraspTask


@dataclass
class RegraspSolution:
    """Optimal values and decisions of one Regrasp episode."""

    task: RegraspTask
    params: dict
    value: float  # optimal expected return from the start
    value_without_regrasp: float  # best expected return of policies that never regrasp
    preload_policy: np.ndarray = field(repr=False)  # [k, i] -> encoded action
    lifted_policy: np.ndarray = field(repr=False)  # [k, L, i] -> encoded action
    preload_value: np.ndarray = field(repr=False)
    lifted_value: np.ndarray = field(repr=False)
    # the decision step at which the best never-regrasp policy lifts
    never_regrasp_lift_step: int = 0

    def decide(self, step: int, lifted: bool, lift_step: int, theta_index: int) -> tuple[int, int]:
        """``(command, target index)`` of the optimal policy at a decision state."""
        n_theta = len(self.task.thetas)
        code = int(
            self.lifted_policy[step, lift_step, theta_index]
            if lifted
            else self.preload_policy[step, theta_index]
        )
        if code < n_theta:
            return REGRASP, code
        return (KEEP if code == n_theta else LIFT), theta_index

    def unit_action(self, command: int, target: int) -> np.ndarray:
        """Return the environment action in [-1, 1]^2 that performs a decision."""
        return self.task.unit_action(command, target)

    def __call__(self, observation) -> np.ndarray:
        """Return the optimal action for an observation of this episode."""
        step, lifted, lift_step, index, moving = decode_state(self.task, observation)
        if moving:
            return self.unit_action(KEEP, index)  # decisions are ignored during a move
        return self.unit_action(*self.decide(step, lifted, lift_step, index))


def decode_state(task: RegraspTask, observation) -> tuple[int, bool, int, int, bool]:
    """``(step, lifted, lift step, theta index, moving)`` from a Regrasp observation."""
    obs = np.asarray(observation, dtype=np.float64)
    step = round((obs[0] + 1.0) / 2.0 * task.horizon)
    lifted = obs[1] > 0
    since = round((obs[2] + 1.0) / 2.0 * task.delay_steps[1]) if lifted else 0
    index = round((obs[3] + 1.0) / 2.0 * (len(task.thetas) - 1))
    moving = round((obs[4] + 1.0) / 2.0 * max(task.move_steps, 1)) > 0
    return step, bool(lifted), step - since, index, bool(moving)


def expected_test_reward(task: RegraspTask, params: dict, t, t_lifted, theta, fraction) -> dict:
    """Return the perturbation test of a grasp, in expectation over the perturbation's draws.

    ``t``, ``t_lifted`` (s) and ``theta`` (rad) broadcast; ``fraction`` is the force fraction
    (1, or the hold fraction during a move). Returns ``metric`` (the metric reward),
    ``survival`` (``w_s`` times the survival probability over the directions and magnitudes),
    ``reward`` (their sum) and ``holds`` (the grasp carries the weight).
    """
    n_dir = task.config["perturbation"]["directions"]
    psi = (2.0 * np.pi / n_dir) * np.arange(n_dir)
    t, t_lifted, theta = (np.asarray(x, dtype=float)[..., None] for x in (t, t_lifted, theta))
    grasp = task.grasp(params, t, t_lifted, theta, fraction, NUMPY, direction=psi)
    prob = common.survival_probability(
        grasp["survival_low"],
        grasp["survival_high"],
        params["max_force"],
        task.config["perturbation"]["spread"],
    )
    metric, survival = task.test_reward(grasp, prob.mean(axis=-1))
    metric = metric[..., 0]
    return {
        "metric": metric,
        "survival": survival,
        "reward": metric + survival,
        "holds": task.holds_weight(grasp)[..., 0] > 0,
    }


def _test_tables(task: RegraspTask, params: dict, k_max: int, l_max: int):
    """Return the expected test rewards and weight-holding flags for every (k, L, i)."""
    k = np.arange(k_max + 1.0)[:, None, None]
    lift = np.arange(l_max + 1.0)[None, :, None]
    theta = task.thetas[None, None, :]
    since = np.maximum(k - lift, 0.0)
    tables = {}
    for name, fraction in (("full", 1.0), ("weak", task.config["regrasp"]["hold_fraction"])):
        test = expected_test_reward(task, params, k * task.dt, since * task.dt, theta, fraction)
        tables[name] = test["reward"]
        tables[f"{name}_holds"] = test["holds"]
    return tables


def solve_regrasp(task: RegraspTask, params: dict) -> RegraspSolution:
    """Optimal policy and value of one Regrasp episode (its observed quantities in ``params``)."""
    params = {k: float(v) for k, v in params.items()}
    cfg_r = task.config["reward"]
    c_t, c_r = cfg_r["time_cost"] * task.dt, cfg_r["regrasp_cost"]
    n_theta = len(task.thetas)
    n_move = task.move_steps
    d_min, d_max = task.delay_steps
    k_pre = task.max_preload_steps
    l_max = k_pre + max(n_move - 1, 0)  # a move may defer the forced lift
    k_max = l_max + d_max + n_move
    tables = _test_tables(task, params, k_max, l_max)
    full, weak = tables["full"], tables["weak"]

    def hazard(j: int) -> float:
        return 1.0 / (d_max - j + 1) if d_min <= j <= d_max else 0.0

    keep_code, lift_code = n_theta, n_theta + 1
    lifted_value = np.full((k_max + 1, l_max + 1, n_theta), np.nan)
    lifted_policy = np.full((k_max + 1, l_max + 1, n_theta), keep_code, dtype=np.int16)
    lifted_value_nr = np.full_like(lifted_value, np.nan)  # never-regrasp values
    for k in range(k_max, -1, -1):
        for lift in range(min(k, l_max), max(k - d_max, -1), -1):
            j = k - lift
            if j >= d_max:
                continue  # the perturbation has certainly come
            h = hazard(j + 1)
            nxt = lifted_value[k + 1, lift] if j + 1 < d_max else 0.0
            nxt_nr = lifted_value_nr[k + 1, lift] if j + 1 < d_max else 0.0
            keep = h * full[k + 1, lift] + (1.0 - h) * nxt
            lifted_value_nr[k, lift] = h * full[k + 1, lift] + (1.0 - h) * nxt_nr
            best, choice = keep.copy(), np.full(n_theta, keep_code)
            if n_move > 0:
                # regrasp from angle i to i' (rows i, columns i')
                survive, value = 1.0, np.zeros((n_theta, n_theta))
                for q in range(1, n_move + 1):
                    if q < n_move:  # in transit at the old angle, weakened: it may drop
                        survive = survive * tables["weak_holds"][k + q, lift][:, None]
                    hq = hazard(j + q)
                    reward_q = (
                        weak[k + q, lift][:, None] if q < n_move else full[k + q, lift][None, :]
                    )
                    value = value + survive * hq * reward_q
                    survive = survive * (1.0 - hq)
                if j + n_move < d_max:
                    value = value + survive * lifted_value[k + n_move, lift][None, :]
                regrasp = value - c_r
                np.fill_diagonal(regrasp, -np.inf)  # the same angle is a keep
                target = np.argmax(regrasp, axis=1)
                better = regrasp[np.arange(n_theta), target] > best
                best = np.where(better, regrasp[np.arange(n_theta), target], best)
                choice = np.where(better, target, choice)
            lifted_value[k, lift], lifted_policy[k, lift] = best, choice

    def lift_now(k: int, values: np.ndarray) -> np.ndarray:
        h = hazard(1)
        later = values[k + 1, k] if d_max > 1 else 0.0
        return h * full[k + 1, k] + (1.0 - h) * later

    preload_value = np.full((l_max + 1, n_theta), np.nan)
    preload_value_nr = np.full_like(preload_value, np.nan)
    lift_value_nr = np.full(l_max + 1, -np.inf)  # lifting at k (never regrasping), from k
    preload_policy = np.full((l_max + 1, n_theta), lift_code, dtype=np.int16)
    for k in range(l_max, -1, -1):
        lifted = lift_now(k, lifted_value)
        lifted_nr = lift_now(k, lifted_value_nr)
        lift_value_nr[k] = lifted_nr[task.initial_index]
        if k >= k_pre:  # the lift is forced
            preload_value[k], preload_value_nr[k] = lifted, lifted_nr
            continue
        keep = preload_value[k + 1] - c_t
        preload_value_nr[k] = np.maximum(lifted_nr, preload_value_nr[k + 1] - c_t)
        best = np.where(keep > lifted, keep, lifted)
        choice = np.where(keep > lifted, keep_code, lift_code)
        if n_move > 0:
            arrive = min(k + n_move, l_max)
            regrasp = np.broadcast_to(
                preload_value[arrive][None, :] - c_r - c_t * n_move, (n_theta, n_theta)
            ).copy()
            np.fill_diagonal(regrasp, -np.inf)
            target = np.argmax(regrasp, axis=1)
            better = regrasp[np.arange(n_theta), target] > best
            best = np.where(better, regrasp[np.arange(n_theta), target], best)
            choice = np.where(better, target, choice)
        preload_value[k], preload_policy[k] = best, choice
    start = task.initial_index
    # Never regrasping, the only choice is when to lift: at k, after k preload intervals.
    costs = lift_value_nr[: k_pre + 1] - c_t * np.arange(min(k_pre, l_max) + 1)
    return RegraspSolution(
        task=task,
        params=params,
        value=float(preload_value[0, start]),
        value_without_regrasp=float(preload_value_nr[0, start]),
        preload_policy=preload_policy,
        lifted_policy=lifted_policy,
        preload_value=preload_value,
        lifted_value=lifted_value,
        never_regrasp_lift_step=int(np.argmax(costs)),
    )


class OptimalRegraspPolicy:
    """The DP-optimal policy for any Regrasp episode, callable on observations alone.

    The episode's quantities are decoded from the observation (float32, so to ~1e-7) and its
    DP solution is cached. With the exact quantities at hand (``info["task"]``), prefer
    :func:`solve_regrasp` directly.
    """

    def __init__(self, task: RegraspTask, cache_size: int = 4096):
        self.task = task
        self.cache: dict[tuple, RegraspSolution] = {}
        self.cache_size = cache_size

    def params_of(self, observation) -> dict:
        """Return the episode's parameters decoded from an observation."""
        obs = np.asarray(observation, dtype=np.float64)[6:]
        params = {}
        for u, (name, bounds, log) in zip(obs, self.task.observed, strict=True):
            low, high = bounds
            if log and high > low:
                params[name] = float(
                    np.exp(np.log(low) + 0.5 * (u + 1.0) * (np.log(high) - np.log(low)))
                )
            else:
                params[name] = float(common.from_unit(u, bounds))
        return params

    def solution(self, observation) -> RegraspSolution:
        """Return the (cached) solution of the episode an observation belongs to."""
        key = tuple(np.asarray(observation, dtype=np.float32)[6:].tolist())
        if key not in self.cache:
            if len(self.cache) >= self.cache_size:
                self.cache.pop(next(iter(self.cache)))
            self.cache[key] = solve_regrasp(self.task, self.params_of(observation))
        return self.cache[key]

    def __call__(self, observation) -> np.ndarray:
        """Return the optimal action for an observation of any episode."""
        return self.solution(observation)(observation)
