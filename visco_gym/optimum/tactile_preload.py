"""References of the Tactile Preload task: clairvoyant, blind, estimate-then-act.

A plan of the task is ``(X, F_n, k, T, c)``: close at offset ``X`` and force ``F_n``, wait
``k`` control intervals (preload ``t_p = k Δ``), lift, carry at once in ``T`` with the
correction ``c``. Its expected return for a given material is
:meth:`~visco_gym.tasks.tactile_preload.TactilePreloadTask.plan_value` (the expectation over
the realized load; the sensor's readings change no outcome, only what a policy knows). Holding
the lifted object only lets the sag creep and costs time, so the references never hold.

- **clairvoyant**: the best plan knowing the material (:func:`clairvoyant_plan`), an upper
  bound on any policy's expected return. For a known material the best correction has a
  closed form (:meth:`~visco_gym.tasks.tactile_preload.TactilePreloadTask.best_correction`);
- **blind**: the best plan for the material prior without touch (:func:`blind_plan`): with no
  readings a policy's decisions follow from the observed quantities alone, so the best blind
  policy is the plan that maximizes the prior-averaged expected return, one correction for
  every material;
- **estimate-then-act**: at the close, the pose and force whose prior-averaged value is best
  when the rest of the plan is adapted to the material (what must be decided before the first
  reading); then at each decision the maximum-likelihood material of the readings so far
  (:func:`fit_material`) and the clairvoyant's continuation for it (:func:`best_continuation`).

Each search is a grid over the plan (every preload step, offsets, forces, transport times, and
for the blind plan corrections) followed by a bounded local refinement of the continuous
coordinates (``scipy.optimize.minimize``, L-BFGS-B) from the best nodes, its forward
differences evaluated in one broadcast call (scipy's own would call the value once per
coordinate: five times the calls, each as dear), then a pattern search from each refined
start (:func:`_zoom`): the best plans lie on kinks of the survival probability, where a gradient
stops. The blind plan starts from more nodes (:data:`BLIND_STARTS`): its prior average of
kinked values has many local optima. The prior is a tensor Gauss-Legendre quadrature in the
logs of the stiffness and time scales.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize

from ..constants import GRAVITY
from ..tasks.tactile import (
    PRIOR_NODES,
    prior_cached,
    prior_nodes,
    reading_sigma,
    time_identified,
)
from ..tasks.tactile_preload import OBSERVED, TactilePreloadTask
from ._differences import batched_forward_differences

GRID = {"offset": 5, "force": 15, "transport_time": 16}
FD_STEP = 1e-7  # the refinement's finite-difference step, in coordinates scaled to [0, 1]
BLIND_GRID = {"offset": 3, "force": 8, "transport_time": 10, "correction": 13}
# The blind plan's starts: its value is a prior average of kinked values, with many local
# optima (on 12 default tasks the best of 3 starts, pattern search included, lay up to 7.0e-3
# below a brute-force grid of the same average, of 10 starts 3.6e-3, at ~2.3x the time)
BLIND_STARTS = 10


@dataclass(frozen=True)
class TactilePreloadPlan:
    """A plan of one episode and its expected return."""

    offset: float  # m
    force: float  # N
    preload_steps: int  # control intervals waited after the close
    transport_time: float  # s
    correction: float  # m
    value: float  # expected return (for the material, or averaged over the prior)

    def preload(self, task: TactilePreloadTask) -> float:
        """Return the plan's preload ``t_p`` (s)."""
        return self.preload_steps * task.dt


def observed_part(params: dict) -> dict:
    """Return the observed quantities of an episode's parameters (the hidden ones left out)."""
    return {name: float(params[name]) for name, _, _ in OBSERVED}


def with_material(params: dict, stiffness_scale, time_scale) -> dict:
    """Return ``params`` with the hidden material set (floats, or arrays of candidates)."""
    out = dict(params)
    out["stiffness_scale"], out["time_scale"] = stiffness_scale, time_scale
    return out


def _axis_values(task: TactilePreloadTask, name: str, count: int) -> np.ndarray:
    low, high = task.action_bounds[name]
    if name == "transport_time" and low > 0:  # the load falls as 1/T^2: finer at short T
        return np.geomspace(low, high, count)
    return np.linspace(low, high, count)


COORDINATES = ("offset", "force", "transport_time", "correction")


def grid_values(
    task: TactilePreloadTask, params: dict, grid: dict, steps=None, lead: int = 0
) -> tuple[np.ndarray, dict]:
    """Return plan values on a grid and its axes.

    The value array has shape ``(*material, steps, offset, force, transport_time[,
    correction])``; ``grid`` gives the node counts (a ``correction`` count adds its axis,
    otherwise each plan takes its best correction), ``lead`` the number of leading axes of the
    candidate materials in ``params``'s hidden entries.
    """
    steps = np.arange(task.max_preload_steps + 1) if steps is None else np.asarray(steps)
    names = [n for n in COORDINATES if n in grid]
    axes = {"steps": steps, **{n: _axis_values(task, n, grid[n]) for n in names}}
    ndim = 1 + len(names)

    def shaped(values, i):
        shape = [1] * ndim
        shape[i] = len(values)
        return np.reshape(values, (1,) * lead + tuple(shape))

    args = {n: shaped(axes[n], i + 1) for i, n in enumerate(names)}

    def plan_values(part: dict) -> np.ndarray:
        return task.plan_value(
            part,
            args["offset"],
            args["force"],
            shaped(steps * task.dt, 0),
            args["transport_time"],
            args.get("correction"),
        )

    if lead != 1:
        return plan_values(params), axes
    # One candidate material at a time: a grid over the prior is millions of plans, whose
    # temporaries, evaluated whole, are fresh memory each and spill the caches (measured: the
    # adaptive grid 2.1x and the blind one 1.2x faster so); the values are the same, element
    # by element (blocks smaller than a material were slower: numpy's passes over short rows).
    count = max(len(v) for v in params.values() if np.ndim(v) > 0)
    parts = [
        plan_values(
            {k: v[m : m + 1] if np.ndim(v) and len(v) == count else v for k, v in params.items()}
        )
        for m in range(count)
    ]
    return np.concatenate(parts), axes


ZOOM_POINTS = 5  # nodes per coordinate of the pattern search's box (its centre among them)
ZOOM_LEVELS = 12  # halvings of the box: from a grid cell either side to ~1/4000 of one


def _zoom(values_at, x, steps: int, value: float, box: np.ndarray, cells: np.ndarray) -> tuple:
    """Return the best point and value of a pattern search from ``x`` at a preload step.

    Each level evaluates a box of :data:`ZOOM_POINTS` nodes per coordinate around the best
    point so far (``cells`` either side at the first level, clipped to ``box``) in one
    broadcast call, moves to its best node if that is better, and halves the box. Unlike a
    gradient, a box sees past the kinks of the survival probability (where the carry's
    clearance or a contact condition starts to bind), along which the best plans lie.
    """
    offsets = np.array(list(itertools.product(np.linspace(-1.0, 1.0, ZOOM_POINTS), repeat=len(x))))
    width = np.asarray(cells, dtype=float)
    for _ in range(ZOOM_LEVELS):
        nodes = np.clip(x + offsets * width, box[:, 0], box[:, 1])
        node_values = values_at(nodes, steps)
        i = int(np.argmax(node_values))
        if node_values[i] > value + 1e-12:
            x, value = nodes[i], float(node_values[i])
        width = 0.5 * width
    return x, value


def _refine(task, params, axes, values, weights=None, starts=3) -> TactilePreloadPlan:
    """Polish the best grid nodes in their continuous coordinates at their preload step.

    ``values`` has the layout of :func:`grid_values` (its materials already averaged with
    ``weights`` when ``params`` holds candidates). From each of the ``starts`` best nodes:
    L-BFGS-B, then a pattern search (:func:`_zoom`) from the better of the node and its
    result, which follows the kinks where the gradient stops (on 40 default tasks the best
    plan of the L-BFGS-B refinement alone lay up to 3.8e-3 below a brute-force grid's, with
    it at most 6e-4). Returns the best plan found, the grid's nodes included.
    """
    names = [n for n in COORDINATES if n in axes]
    box = np.array([task.action_bounds[n] for n in names], dtype=float)
    cells = (box[:, 1] - box[:, 0]) / np.maximum([len(axes[n]) - 1 for n in names], 1)
    scale = np.where(box[:, 1] > box[:, 0], box[:, 1] - box[:, 0], 1.0)
    lower, upper = box[:, 0] / scale, box[:, 1] / scale

    def values_at(points, steps) -> np.ndarray:
        """Plan values at ``points`` (a row of coordinates each), in one broadcast call."""
        columns = {n: points[:, i, None] for i, n in enumerate(names)}
        v = task.plan_value(
            params,
            columns["offset"],
            columns["force"],
            steps * task.dt,
            columns["transport_time"],
            columns.get("correction"),
        )
        v = np.asarray(v, dtype=float).reshape(len(points), -1)
        return v @ weights if weights is not None else v[:, 0]

    # scipy's own finite differences would evaluate the value once per coordinate
    loss_and_gradient = batched_forward_differences(
        lambda points, steps: -values_at(points * scale, steps), lower, upper, FD_STEP
    )

    best: TactilePreloadPlan | None = None
    flat = values.reshape(-1)
    for index in np.argsort(flat)[::-1][:starts]:
        node = np.unravel_index(index, values.shape)
        steps = int(axes["steps"][node[0]])
        x0 = np.array([axes[n][i] for n, i in zip(names, node[1:], strict=True)])
        res = minimize(
            loss_and_gradient,
            x0 / scale,
            args=(steps,),
            jac=True,
            method="L-BFGS-B",
            bounds=list(zip(lower, upper, strict=True)),
        )
        refined = np.clip(res.x * scale, box[:, 0], box[:, 1])
        # the value at the point returned (L-BFGS-B's res.fun may belong to another iterate)
        refined_value = float(values_at(refined[None, :], steps)[0])
        start = (x0, float(flat[index]))
        if refined_value > start[1] + 1e-12:
            start = (refined, refined_value)
        for x, v in (start, _zoom(values_at, start[0], steps, start[1], box, cells)):
            if best is None or v > best.value + 1e-12:
                best = _plan(task, params, dict(zip(names, x, strict=True)), steps, v)
    return best


def _plan(task, params, coords: dict, steps: int, value: float) -> TactilePreloadPlan:
    """Return a plan of coordinates; a plan without a correction takes the material's best."""
    correction = coords.get("correction")
    if correction is None:
        t_p, transport = steps * task.dt, coords["transport_time"]
        test = task.placement(
            params, coords["offset"], coords["force"], t_p + transport, transport, transport
        )
        correction = float(np.asarray(test["correction"]).ravel()[0])
    return TactilePreloadPlan(
        float(coords["offset"]),
        float(coords["force"]),
        int(steps),
        float(coords["transport_time"]),
        float(correction),
        float(value),
    )


def clairvoyant_plan(
    task: TactilePreloadTask, params: dict, grid: dict | None = None
) -> TactilePreloadPlan:
    """Return the best plan of an episode knowing its material.

    Parameters
    ----------
    task : TactilePreloadTask
        The task (``env.unwrapped.task``).
    params : dict
        The episode's parameters, e.g. ``info["task"]`` from ``reset`` (hidden ones included).
    grid : dict, optional
        Grid nodes per continuous coordinate (``offset``, ``force``, ``transport_time``); the
        correction is the material's best, in closed form.
    """
    params = {k: float(v) for k, v in params.items()}
    values, axes = grid_values(task, params, {**GRID, **(grid or {})})
    return _refine(task, params, axes, values)


@dataclass(frozen=True)
class PriorAnalysis:
    """What the prior alone decides for an episode: the blind plan, the adaptive pose."""

    blind: TactilePreloadPlan
    offset: float  # the adaptive pose: best prior-averaged value, the rest adapted
    force: float
    adaptive_value: float  # the prior average of the material's best continuation


def _prior_candidates(task: TactilePreloadTask, params: dict, nodes, what: str) -> tuple:
    """Return the prior's materials, its candidates for a grid of ``ndim`` axes, its weights."""
    task.require_one_material(what)
    observed = observed_part(params)
    s, g, w = prior_nodes(task, nodes)

    def candidates(ndim):
        shape = (-1,) + (1,) * ndim
        return with_material(observed, s.reshape(shape), g.reshape(shape))

    return with_material(observed, s, g), candidates, w


def _blind(task: TactilePreloadTask, params: dict, nodes, blind_grid=None) -> TactilePreloadPlan:
    materials, candidates, w = _prior_candidates(task, params, nodes, "the blind optimum")
    blind_grid = {**BLIND_GRID, **(blind_grid or {})}
    values, axes = grid_values(task, candidates(len(blind_grid) + 1), blind_grid, lead=1)
    return _refine(
        task, materials, axes, np.tensordot(w, values, axes=1), weights=w, starts=BLIND_STARTS
    )


def adaptive_pose(
    task: TactilePreloadTask, params: dict, nodes=PRIOR_NODES, grid=None
) -> tuple[float, float, float]:
    """Return the adaptive pose ``(offset, force, value)`` of an episode.

    The pose (m) and force (N) whose prior-averaged value (the ``value``) is best when the rest
    of the plan is adapted to the material: what estimate-then-act decides at the close, before
    the first reading. Observed quantities only.
    """
    _, candidates, w = _prior_candidates(task, params, nodes, "the adaptive pose")
    grid = {**GRID, **(grid or {})}
    values, axes = grid_values(task, candidates(len(grid) + 1), grid, lead=1)
    adaptive = np.tensordot(w, values.max(axis=(1, 4)), axes=1)  # (X, F)
    i, j = np.unravel_index(np.argmax(adaptive), adaptive.shape)
    return float(axes["offset"][i]), float(axes["force"][j]), float(adaptive[i, j])


def prior_analysis(
    task: TactilePreloadTask, params: dict, nodes=PRIOR_NODES, grid=None, blind_grid=None
) -> PriorAnalysis:
    """Return the blind plan and the adaptive pose of an episode (observed quantities only)."""
    return PriorAnalysis(
        _blind(task, params, nodes, blind_grid), *adaptive_pose(task, params, nodes, grid)
    )


def blind_plan(task: TactilePreloadTask, params: dict, nodes=PRIOR_NODES) -> TactilePreloadPlan:
    """Return the best plan for the material prior, without touch (observed quantities only)."""
    return _blind(task, params, nodes)


# The two parts of a prior analysis cached apart: estimate-then-act needs only the pose, whose
# grid costs a fraction of the blind plan's search (~0.45 s against ~1.6 s a task), the blind
# policy only the plan
_BLIND_CACHE: dict = {}
_POSE_CACHE: dict = {}


def cached_prior_analysis(task: TactilePreloadTask, params: dict, nodes=PRIOR_NODES):
    """:func:`prior_analysis`, cached per config and observed quantities (policies share it).

    The sensor does not enter the prior analysis, so tasks that differ only in their sensor
    (a noise sweep) share the entries (:func:`~visco_gym.tasks.tactile.prior_cached`).
    """
    return PriorAnalysis(
        cached_blind_plan(task, params, nodes), *cached_adaptive_pose(task, params, nodes)
    )


def cached_blind_plan(
    task: TactilePreloadTask, params: dict, nodes=PRIOR_NODES
) -> TactilePreloadPlan:
    """:func:`blind_plan`, cached as :func:`cached_prior_analysis` is."""
    observed = observed_part(params)
    return prior_cached(_BLIND_CACHE, task, observed, nodes, lambda: _blind(task, params, nodes))


def cached_adaptive_pose(task: TactilePreloadTask, params: dict, nodes=PRIOR_NODES) -> tuple:
    """:func:`adaptive_pose`, cached as :func:`cached_prior_analysis` is."""
    observed = observed_part(params)
    return prior_cached(
        _POSE_CACHE, task, observed, nodes, lambda: adaptive_pose(task, params, nodes)
    )


@dataclass(frozen=True)
class Continuation:
    """The best rest of an episode from a decision: when to lift, how to carry."""

    lift_step: int  # the preload step to lift at (>= the current one)
    transport_time: float  # s
    correction: float  # m
    value: float  # expected return of the rest (costs from the close on)


def best_continuation(
    task: TactilePreloadTask,
    params: dict,
    offset: float,
    force: float,
    from_step: int,
    weights: np.ndarray | None = None,
    last_step: int | None = None,
) -> Continuation:
    """Return the best lift step ``>= from_step``, transport time and correction for a material.

    The pose and force are fixed (chosen at the close); ``params`` holds the material (its
    hidden keys, e.g. an estimate): what the clairvoyant would do from here on for it. With
    ``weights`` the hidden keys are arrays of candidate materials, the value is their weighted
    mean and one correction must serve them all (a grid). ``last_step`` bounds the lift step
    (``from_step`` itself once lifted).
    """
    last = task.max_preload_steps if last_step is None else int(last_step)
    steps = np.arange(int(from_step), last + 1)
    times = _axis_values(task, "transport_time", 48)
    if weights is None:
        params = {k: float(v) for k, v in params.items()}
        values = task.plan_value(params, offset, force, steps[:, None] * task.dt, times[None, :])
        k, m = np.unravel_index(np.argmax(values), values.shape)

        def value(transport, correction=None):
            at = steps[k] * task.dt
            return float(task.plan_value(params, offset, force, at, transport, correction))

        res = minimize(
            lambda z: -value(z[0]),
            [times[m]],
            method="L-BFGS-B",
            bounds=[(times[max(m - 1, 0)], times[min(m + 1, len(times) - 1)])],
        )
        transport = float(res.x[0]) if value(float(res.x[0])) > values[k, m] else float(times[m])
        plan = _plan(
            task,
            params,
            {"offset": offset, "force": force, "transport_time": transport},
            int(steps[k]),
            value(transport),
        )
        return Continuation(plan.preload_steps, plan.transport_time, plan.correction, plan.value)
    candidates = {
        key: (np.asarray(v)[:, None, None, None] if np.ndim(v) else v) for key, v in params.items()
    }
    corrections = _axis_values(task, "correction", 31)
    values = np.tensordot(
        weights,
        task.plan_value(
            candidates,
            offset,
            force,
            steps[:, None, None] * task.dt,
            times[None, :, None],
            corrections[None, None, :],
        ),
        axes=1,
    )
    k, m, c = np.unravel_index(np.argmax(values), values.shape)
    return Continuation(
        int(steps[k]), float(times[m]), float(corrections[c]), float(values[k, m, c])
    )


def predicted_readings(
    task: TactilePreloadTask,
    params: dict,
    force: float,
    times,
    lifted_for,
    stiffness_scale,
    time_scale,
) -> dict:
    """Return the noiseless readings of the pads at ``times`` for a material.

    ``times`` (s since the close) and ``lifted_for`` (s since the lift, -1 before it)
    broadcast with the material's scales; returns ``{"indentation", "radius", "shear"}`` (m).
    """
    p = with_material(params, stiffness_scale, time_scale)
    times = np.asarray(times, dtype=float)
    lifted_for = np.asarray(lifted_for, dtype=float)
    a, k_n, k_t, _ = task.pad(p, force, times, np.maximum(lifted_for, 0.0))
    weight = params["mass"] * GRAVITY
    return {
        "indentation": force / k_n,
        "radius": a,
        "shear": np.where(lifted_for >= 0, weight / (2.0 * k_t), 0.0),
    }


def fit_material(
    task: TactilePreloadTask, params: dict, force: float, readings: list
) -> tuple[float, float]:
    """Return the maximum-likelihood ``(stiffness scale, time scale)`` of the readings.

    ``readings`` are physical (``task.decode_readings``), each with ``lifted_for``: the time
    since the lift (s), -1 before it. A reading's model is the pads' indentation
    ``F / K_n(t)``, contact radius ``a(t)`` and, once lifted, the sag ``W / (2 K_t)``, at the
    commanded force, with independent Gaussian errors of the sensor's noise and quantization.
    The likelihood is maximized over the prior's box in log coordinates: a grid, then
    ``scipy.optimize.least_squares`` from its best node. With readings at t = 0 only, the time
    scale is not identified and stays at the prior's median.
    """
    task.require_one_material("the maximum-likelihood material estimate")
    cfg = task.config
    sensor = cfg["sensor"]
    times = np.array([r["time"] for r in readings])
    lifted_for = np.array([r["lifted_for"] for r in readings])
    quantities = ("indentation", "radius", "shear")
    observed = {q: np.array([[r[f"{q}_1"], r[f"{q}_2"]] for r in readings]) for q in quantities}
    sigma = {q: reading_sigma(sensor[q], task.scales[q]) for q in quantities}
    (s_low, s_high), (g_low, g_high) = cfg["hidden"]["stiffness_scale"], cfg["hidden"]["time_scale"]
    median = math.sqrt(g_low * g_high)
    identified = time_identified(readings) and g_high > g_low

    def cost_terms(s, g, t, lifted):
        predicted = predicted_readings(task, params, force, t, lifted, s, g)
        return [
            (observed[q].T[(slice(None),) + (None,) * (np.ndim(predicted[q]) - 1)] - predicted[q])
            / sigma[q]
            for q in quantities
        ]

    s_axis = np.linspace(math.log(s_low), math.log(s_high), 25)
    g_axis = np.linspace(math.log(g_low), math.log(g_high), 25) if identified else np.zeros(1)
    zs, zg = np.meshgrid(s_axis, g_axis, indexing="ij")
    s_grid = np.exp(zs)[..., None]
    g_grid = np.exp(zg)[..., None] if identified else median
    terms = cost_terms(s_grid, g_grid, times, lifted_for)
    cost = sum((term**2).sum(axis=(0, -1)) for term in terms)
    i, j = np.unravel_index(np.argmin(cost), cost.shape)
    start = np.array([s_axis[i], g_axis[j]])

    def residuals(z):
        g = math.exp(z[1]) if identified else median
        return np.concatenate(
            [term.ravel() for term in cost_terms(math.exp(z[0]), g, times, lifted_for)]
        )

    if s_high > s_low:
        lower = np.array([math.log(s_low), math.log(g_low) if identified else -1.0])
        upper = np.array([math.log(s_high), math.log(g_high) if identified else 1.0])
        fit = least_squares(
            residuals,
            np.clip(start, lower, upper),
            bounds=(lower, upper),
            xtol=1e-12,
            ftol=1e-12,
            gtol=1e-12,
        )
        start = fit.x
    return float(math.exp(start[0])), float(math.exp(start[1])) if identified else median
