"""References of the Tactile Regrasp task: clairvoyant, blind, estimate-then-act.

A plan of the task is ``(j, k, h, c)``: regrasp at once to grid angle ``j`` (or stay at the
first grasp), lift after ``k`` control intervals, hold ``h`` intervals, insert with the
correction ``c = (c_x, c_z)``. Its expected return for a given material is
:meth:`~visco_gym.tasks.tactile_regrasp.TactileRegraspTask.plan_value` (the expectation over
the realized press; the readings change no outcome, only what a policy knows).

Why plans suffice for the clairvoyant: the task is deterministic but for the realized press,
which is revealed only by the insertion, and the grasp at the insertion depends only on the
angle then, the ages and the force (the model is quasi-linear in the load history): a regrasp
later than the first decision, or a second one, reaches no state a first-decision regrasp to
the final angle does not reach sooner and for less. So the best plan over every ``(j, k, h)`` is
the clairvoyant optimum (the dynamic program's value), an upper bound on any policy.

- **clairvoyant** (:func:`clairvoyant_plan`): every ``(j, k, h)``, each with its best correction
  in closed form (:meth:`~visco_gym.tasks.tactile_regrasp.TactileRegraspTask.best_correction`);
- **never-regrasp** (:func:`clairvoyant_plan` with ``regrasp=False``): the same kept at the first
  grasp, the best policy that never regrasps (it knows the material);
- **blind** (:func:`blind_plan`): with no readings a policy's decisions follow from the observed
  quantities alone, so the best blind policy is the plan that maximizes the prior-averaged
  expected return with one correction for every material. The prior is a tensor Gauss-Legendre
  quadrature in the logs of the two scales; the correction is searched on a grid per plan (plans
  in the order of an upper bound, the prior average of each material's own best, so the search
  stops early and exactly), then refined by Nelder-Mead;
- **estimate-then-act**: the maximum-likelihood material of the readings so far
  (:func:`fit_material`) and the clairvoyant's continuation from the current state for it
  (:func:`best_continuation`). Its first decision waits one interval: a reading at t = 0 fixes
  the stiffness scale but not the time scale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize

from ..tasks.regrasp import KEEP, LIFT, REGRASP
from ..tasks.tactile import (
    PRIOR_NODES,
    prior_cached,
    prior_nodes,
    reading_sigma,
    time_identified,
)
from ..tasks.tactile_regrasp import OBSERVED, TactileRegraspTask

BLIND_GRID = (31, 21)  # corrections c_x, c_z searched per plan
REFINED = 3  # plans whose best correction is refined
FIT_GRID = 41  # per log scale


@dataclass(frozen=True)
class TactileRegraspPlan:
    """A plan of one episode and its expected return."""

    index: int  # grid angle of the insertion (the first grasp's: no regrasp)
    lift_step: int  # control intervals of preload before the lift
    hold_steps: int  # intervals held after the lift
    correction: tuple[float, float]  # m, (c_x, c_z)
    value: float  # expected return (for the material, or averaged over the prior)


def observed_part(params: dict) -> dict:
    """Return the observed quantities and the first grasp of an episode (the material left out)."""
    out = {name: float(params[name]) for name, _, _ in OBSERVED}
    out["initial_index"] = float(params["initial_index"])
    return out


def with_material(task: TactileRegraspTask, params: dict, stiffness_scale, time_scale) -> dict:
    """Return ``params`` with the hidden material set (floats, or arrays of candidates).

    The derived terms (the drift's zero among them) are recomputed: :meth:`~visco_gym.tasks.
    tactile_regrasp.TactileRegraspTask.derive`.
    """
    out = dict(params)
    out["stiffness_scale"], out["time_scale"] = stiffness_scale, time_scale
    return task.derive(out)


def _plan_axes(task: TactileRegraspTask, first_step: int = 0, index_now=None, held_from=None):
    """Candidate ``(j, k, h)`` of the plans from a state, as broadcastable arrays, and feasibility.

    Before the lift (``held_from`` None) at decision ``first_step`` with fingertips 2-3 at
    ``index_now``; once lifted, ``first_step`` is the lift's step and holds start at
    ``held_from``.
    """
    grid = np.arange(len(task.thetas))
    if held_from is not None:
        j = np.array([index_now])[:, None, None]
        k = np.array([first_step])[None, :, None]
        h = np.arange(held_from, task.max_hold_steps + 1)[None, None, :]
        return j, k, h, np.ones((1, 1, h.size), dtype=bool)
    j = grid[:, None, None]
    k = np.arange(first_step, task.max_preload_steps + task.move_steps + 1)[None, :, None]
    h = np.arange(task.max_hold_steps + 1)[None, None, :]
    moved = j != index_now
    earliest = first_step + task.move_steps * moved
    # the lift is forced at the first free decision at or after max_preload
    latest = np.maximum(task.max_preload_steps, earliest)
    feasible = (k >= earliest) & (k <= latest) & np.ones_like(h, dtype=bool)
    return j, k, h, feasible


def _values(task, params, j, k, h, correction=None):
    """Return the expected returns of plans ``(j, k, h)`` (costs counted from the close)."""
    return task.plan_value(params, j, k * task.dt, h * task.dt, correction)


def clairvoyant_plan(task: TactileRegraspTask, params: dict, regrasp: bool = True):
    """Return the best plan knowing the material (``regrasp=False``: kept at the first grasp)."""
    first = int(params["initial_index"])
    j, k, h, feasible = _plan_axes(task, 0, first)
    if not regrasp:
        feasible = feasible & (j == first)
    values = np.where(feasible, _values(task, params, j, k, h), -np.inf)
    a, b, c = np.unravel_index(int(np.argmax(values)), values.shape)
    jj, kk, hh = int(j[a, 0, 0]), int(k[0, b, 0]), int(h[0, 0, c])
    c_x, c_z = task.best_correction(task.plan_terms(params, jj, kk * task.dt, hh * task.dt))
    return TactileRegraspPlan(jj, kk, hh, (float(c_x), float(c_z)), float(values[a, b, c]))


def _prior_terms(task, params, nodes, jj, kk, hh) -> dict:
    """Return the insertion terms of plans (flat ``jj, kk, hh``) over the prior's nodes (last)."""
    s, g, _ = nodes
    candidates = with_material(task, params, s[None, :], g[None, :])
    t_t = hh[:, None] * task.dt + params["transport"]
    return task.insertion_terms(candidates, jj[:, None], kk[:, None] * task.dt + t_t, t_t)


def blind_plan(task: TactileRegraspTask, params: dict, nodes=PRIOR_NODES) -> TactileRegraspPlan:
    """Return the best plan for the material prior, one correction for every material."""
    task.require_one_material("the blind optimum")
    first = int(params["initial_index"])
    prior = prior_nodes(task, nodes)
    weights = prior[2]
    j, k, h, feasible = _plan_axes(task, 0, first)
    jj, kk, hh = (np.broadcast_to(a, feasible.shape)[feasible] for a in (j, k, h))
    terms = _prior_terms(task, params, prior, jj, kk, hh)
    cfg_r = task.config["reward"]
    cost = cfg_r["time_cost"] * ((kk + hh) * task.dt + params["transport"])
    cost = cost + cfg_r["regrasp_cost"] * (jj != first)
    own_x, own_z = task.best_correction(terms)  # each material's own best correction
    own_best = task.success_probability(terms, own_x, own_z)
    bound = own_best @ weights - cost  # no single correction does better than each its own
    low, high = task.correction_bounds
    candidates = []  # (value, plan, c_x, c_z) of the best plans searched
    for p in np.argsort(-bound):
        if len(candidates) >= REFINED and bound[p] <= candidates[REFINED - 1][0]:
            break  # no later plan can beat the ones kept
        # corrections: a grid over the span of the materials' own best ones (and 1 mm beyond),
        # each material's own best, and their prior mean
        span_x = (float(own_x[p].min()) - 1e-3, float(own_x[p].max()) + 1e-3)
        span_z = (float(own_z[p].min()) - 1e-3, float(own_z[p].max()) + 1e-3)
        gx, gz = np.meshgrid(
            np.linspace(*span_x, BLIND_GRID[0]), np.linspace(*span_z, BLIND_GRID[1]), indexing="ij"
        )
        c_x = np.concatenate([gx.ravel(), own_x[p], [own_x[p] @ weights]])
        c_z = np.concatenate([gz.ravel(), own_z[p], [own_z[p] @ weights]])
        c_x, c_z = np.clip(c_x, low, high), np.clip(c_z, low, high)
        one = {key: value[p][:, None] for key, value in terms.items()}  # nodes x corrections
        averaged = weights @ task.success_probability(one, c_x[None, :], c_z[None, :])
        m = int(np.argmax(averaged))
        candidates.append((float(averaged[m] - cost[p]), int(p), float(c_x[m]), float(c_z[m])))
        # the best REFINED so far, ties in the order searched (a stable sort of the kept few)
        candidates.sort(key=lambda c: -c[0])
        del candidates[REFINED:]
    best = None
    for value, p, cx0, cz0 in candidates[:REFINED]:
        one = {key: v[p : p + 1] for key, v in terms.items()}

        def loss(c, one=one):
            c = np.clip(c, low, high)
            return -float(task.success_probability(one, c[0], c[1])[0] @ weights)

        res = minimize(
            loss,
            [cx0, cz0],
            method="Nelder-Mead",
            options={"xatol": 1e-7, "fatol": 1e-9, "initial_simplex": _simplex(cx0, cz0, 2e-5)},
        )
        refined = -loss(res.x) - float(cost[p])
        correction = (cx0, cz0)
        if refined > value:
            correction, value = tuple(float(c) for c in np.clip(res.x, low, high)), refined
        if best is None or value > best.value:
            best = TactileRegraspPlan(int(jj[p]), int(kk[p]), int(hh[p]), correction, value)
    return best


_BLIND_CACHE: dict = {}


def cached_blind_plan(
    task: TactileRegraspTask, params: dict, nodes=PRIOR_NODES
) -> TactileRegraspPlan:
    """:func:`blind_plan` of an episode's observed quantities, cached per config and those.

    The sensor does not enter the blind plan, so tasks that differ only in their sensor (a
    noise sweep) share the entries (:func:`~visco_gym.tasks.tactile.prior_cached`).
    """
    observed = observed_part(params)
    return prior_cached(
        _BLIND_CACHE, task, observed, nodes, lambda: blind_plan(task, observed, nodes)
    )


def _simplex(x: float, z: float, step: float) -> np.ndarray:
    return np.array([[x, z], [x + step, z], [x, z + step]])


def best_continuation(task: TactileRegraspTask, params: dict, progress: dict, lift_step=None):
    """Return the clairvoyant's next ``(command, index, correction)`` for a material.

    ``progress``: :meth:`~visco_gym.tasks.tactile_regrasp.TactileRegraspTask.decode_progress`
    of the current observation; ``lift_step`` the step of the lift once lifted. Costs already
    spent are common to every continuation and left out.
    """
    step, now = progress["step"], progress["theta_index"]
    if progress["move_left"] > 0:
        return KEEP, None, (0.0, 0.0)
    if progress["lifted"]:
        held = step - lift_step - 1
        j, k, h, feasible = _plan_axes(task, lift_step, now, held_from=held)
    else:
        j, k, h, feasible = _plan_axes(task, step, now)
    values = _values(task, params, j, k, h)
    # plan_value charges a regrasp away from the first grasp; from here one away from ``now``
    extra = (1.0 * (j != now)) - (1.0 * (j != params["initial_index"]))
    values = values - task.config["reward"]["regrasp_cost"] * extra
    values = np.where(feasible, values, -np.inf)
    a, b, c = np.unravel_index(int(np.argmax(values)), values.shape)
    jj, kk, hh = int(j[a, 0, 0]), int(k[0, b, 0]), int(h[0, 0, c])
    if progress["lifted"]:
        if hh > held:
            return KEEP, None, (0.0, 0.0)
        terms = task.plan_terms(params, jj, kk * task.dt, hh * task.dt)
        c_x, c_z = task.best_correction(terms)
        return LIFT, None, (float(c_x), float(c_z))
    if jj != now:
        return REGRASP, jj, (0.0, 0.0)
    return (LIFT if kk <= step else KEEP), None, (0.0, 0.0)


def predicted_readings(task: TactileRegraspTask, params: dict, readings: list):
    """Return the noiseless indentation, radius and shear of each reading for ``params``.

    Each reading carries the state it was taken in: ``index`` (grid angle), ``fraction`` (of
    the grasp force), ``lifted_for`` (s since the lift, -1 before). Arrays of shape
    ``(readings, *candidates)``.
    """
    index = np.array([r["index"] for r in readings], dtype=float)
    fraction = np.array([r["fraction"] for r in readings], dtype=float)
    t = np.array([r["time"] for r in readings], dtype=float)
    lifted_for = np.array([r["lifted_for"] for r in readings], dtype=float)
    lifted = lifted_for >= 0
    t_t = np.where(lifted, lifted_for, 0.0)
    extra = np.ndim(params["stiffness_scale"])
    shape = (-1,) + (1,) * extra
    index, fraction, t, t_t = (a.reshape(shape) for a in (index, fraction, t, t_t))
    entries, contacts = task.grasp(params, index, fraction, t, t_t)
    pad_1 = contacts[0]
    shear = task.pad_shear(params, entries, contacts) * lifted.reshape(shape)
    return pad_1[7] / pad_1[4], pad_1[9], shear


def fit_material(task: TactileRegraspTask, observed: dict, readings: list) -> tuple:
    """Return the maximum-likelihood ``(stiffness_scale, time_scale)`` of the readings.

    Gaussian readings (noise plus the quantum's uniform error): least squares in the logs of
    the scales over the prior's box, from the best node of a grid. Before the readings span
    time the time scale is the prior's median.
    """
    task.require_one_material("the maximum-likelihood material estimate")
    cfg = task.config
    s_low, s_high = cfg["hidden"]["stiffness_scale"]
    g_low, g_high = cfg["hidden"]["time_scale"]
    sigma = [
        reading_sigma(cfg["sensor"][q], task.scales[q]) for q in ("indentation", "radius", "shear")
    ]
    data = [np.array([r[f"{q}_1"] for r in readings]) for q in ("indentation", "radius", "shear")]
    lifted = np.array([r["lifted_for"] >= 0 for r in readings])

    def residual_blocks(s, g):
        params = with_material(task, observed, s, g)
        predicted = predicted_readings(task, params, readings)
        blocks = []
        for i, (pred, y, sd) in enumerate(zip(predicted, data, sigma, strict=True)):
            diff = (pred - y.reshape((-1,) + (1,) * (np.ndim(pred) - 1))) / sd
            if i == 2:  # the shear only after the lift
                diff = diff[lifted]
            blocks.append(diff)
        return blocks

    identified = time_identified(readings)
    log_s = np.linspace(math.log(s_low), math.log(s_high), FIT_GRID)
    if identified:
        log_g = np.linspace(math.log(g_low), math.log(g_high), FIT_GRID)
    else:  # the prior's median
        log_g = np.array([0.5 * (math.log(g_low) + math.log(g_high))])
    ss, gg = np.meshgrid(np.exp(log_s), np.exp(log_g), indexing="ij")
    cost = sum((b**2).sum(axis=0) for b in residual_blocks(ss.ravel(), gg.ravel()))
    best = int(np.argmin(cost))
    z0 = [math.log(ss.ravel()[best]), math.log(gg.ravel()[best])]
    if not identified:
        res = least_squares(
            lambda z: np.concatenate(
                [b.ravel() for b in residual_blocks(math.exp(z[0]), gg[0, 0])]
            ),
            z0[:1],
            bounds=([math.log(s_low)], [math.log(s_high)]),
        )
        return float(math.exp(res.x[0])), float(gg[0, 0])
    res = least_squares(
        lambda z: np.concatenate(
            [b.ravel() for b in residual_blocks(math.exp(z[0]), math.exp(z[1]))]
        ),
        z0,
        bounds=([math.log(s_low), math.log(g_low)], [math.log(s_high), math.log(g_high)]),
    )
    return float(math.exp(res.x[0])), float(math.exp(res.x[1]))
