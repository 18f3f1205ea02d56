"""References of the Tactile Preload task: clairvoyant, blind, estimate-then-act.

A plan of the task is ``(X, F_n, k, T)``: close at offset ``X`` and force ``F_n``, wait ``k``
control intervals (preload ``t_p = k Δ``), carry in ``T``. Its expected return for a given
material is :meth:`~visco_gym.tasks.tactile_preload.TactilePreloadTask.plan_value` (the
expectation over the realized load; the sensor's readings change no outcome, only what a
policy knows).

- **clairvoyant**: the best plan knowing the material (:func:`clairvoyant_plan`), an upper
  bound on any policy's expected return;
- **blind**: the best plan for the material prior without touch (:func:`blind_plan`): with no
  readings a policy's decisions follow from the observed quantities alone, so the best blind
  policy is the plan that maximizes the prior-averaged expected return;
- **estimate-then-act**: at the close, the pose and force whose prior-averaged value is best
  when the rest of the plan is adapted to the material (what must be decided before the first
  reading); then at each decision the maximum-likelihood material of the readings so far
  (:func:`fit_material`) and the clairvoyant's continuation for it (:func:`best_continuation`).

Each search is a grid over the plan (every preload step, offsets, forces, transport times)
followed by a bounded local refinement of the continuous coordinates
(``scipy.optimize.minimize``, L-BFGS-B) from the best nodes; the prior is a tensor
Gauss-Legendre quadrature in the log of the stiffness and time scales.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize

from ..tasks import tactile
from ..tasks.tactile_preload import OBSERVED, TactilePreloadTask

GRID = {"offset": 5, "force": 15, "transport_time": 16}


@dataclass(frozen=True)
class TactilePreloadPlan:
    """A plan of one episode and its expected return."""

    offset: float  # m
    force: float  # N
    preload_steps: int  # control intervals waited after the close
    transport_time: float  # s
    value: float  # expected return (for the material, or averaged over the prior)

    def preload(self, task: TactilePreloadTask) -> float:
        """Return the plan's preload ``t_p`` (s)."""
        return self.preload_steps * task.dt


def observed_part(params: dict) -> dict:
    """Return the observed quantities of an episode's parameters (the hidden ones left out)."""
    return {name: float(params[name]) for name, _, _ in OBSERVED}


def _axes(task: TactilePreloadTask, grid: dict, steps=None) -> dict:
    bounds = task.action_bounds
    t_low, t_high = bounds["transport_time"]
    steps = np.arange(task.max_preload_steps + 1) if steps is None else np.asarray(steps)
    return {
        "steps": steps,
        "offset": np.linspace(*bounds["offset"], grid["offset"]),
        "force": np.linspace(*bounds["force"], grid["force"]),
        "transport_time": np.geomspace(t_low, t_high, grid["transport_time"])
        if t_low > 0
        else np.linspace(t_low, t_high, grid["transport_time"]),
    }


def _with_material(params: dict, stiffness_scale, time_scale) -> dict:
    out = dict(params)
    out["stiffness_scale"], out["time_scale"] = stiffness_scale, time_scale
    return out


def grid_values(task: TactilePreloadTask, params: dict, axes: dict, lead: int = 0) -> np.ndarray:
    """Plan values on a grid, shape ``(*material, steps, offset, force, transport_time)``.

    ``lead`` is the number of leading axes of the materials in ``params``'s hidden entries.
    """
    pad = (1,) * lead

    def axis(values, i):
        shape = [1, 1, 1, 1]
        shape[i] = len(values)
        return np.reshape(values, pad + tuple(shape))

    return task.plan_value(
        params,
        axis(axes["offset"], 1),
        axis(axes["force"], 2),
        axis(axes["steps"] * task.dt, 0),
        axis(axes["transport_time"], 3),
    )


def _refine(task, params, axes, values, fixed_steps, weights=None, starts=3):
    """Polish the best grid nodes in ``(X, F_n, T)`` at their preload step; best plan found."""
    bounds = task.action_bounds
    names = ("offset", "force", "transport_time")
    box = [bounds[n] for n in names]
    scale = np.array([hi - lo for lo, hi in box])
    scale[scale == 0] = 1.0
    low, high = (np.array(side) for side in zip(*box, strict=True))
    flat = values.reshape(-1)
    best = None
    for index in np.argsort(flat)[::-1][:starts]:
        k, i, j, m = np.unravel_index(index, values.shape)
        steps = int(axes["steps"][k]) if fixed_steps is None else int(fixed_steps)
        x0 = np.array([axes["offset"][i], axes["force"][j], axes["transport_time"][m]])

        def negative(z, steps=steps, scale=scale):
            x = np.asarray(z) * scale
            v = task.plan_value(params, x[0], x[1], steps * task.dt, x[2])
            v = np.asarray(v, dtype=float)
            return -float(v.ravel() @ weights if weights is not None else v)

        res = minimize(
            negative,
            x0 / scale,
            method="L-BFGS-B",
            bounds=[(lo / s, hi / s) for (lo, hi), s in zip(box, scale, strict=True)],
            options={"eps": 1e-7},
        )
        candidates = [
            (float(flat[index]), x0),
            (-float(res.fun), np.clip(res.x * scale, low, high)),
        ]
        for value, x in candidates:
            if best is None or value > best.value + 1e-12:
                best = TactilePreloadPlan(float(x[0]), float(x[1]), steps, float(x[2]), value)
    return best


def clairvoyant_plan(
    task: TactilePreloadTask, params: dict, grid: dict | None = None
) -> TactilePreloadPlan:
    """Return the best plan of an episode knowing its material (``params`` with the hidden keys).

    Parameters
    ----------
    task : TactilePreloadTask
        The task (``env.unwrapped.task``).
    params : dict
        The episode's parameters, e.g. ``info["task"]`` from ``reset`` (hidden ones included).
    grid : dict, optional
        Grid nodes per continuous coordinate (``offset``, ``force``, ``transport_time``).
    """
    params = {k: float(v) for k, v in params.items()}
    axes = _axes(task, {**GRID, **(grid or {})})
    values = grid_values(task, params, axes)
    return _refine(task, params, axes, values, None)


def prior_nodes(
    task: TactilePreloadTask, nodes=(7, 5)
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quadrature ``(stiffness scales, time scales, weights)`` of the hidden material's prior."""
    s_nodes, s_w = tactile.log_uniform_nodes(task.config["hidden"]["stiffness_scale"], nodes[0])
    g_nodes, g_w = tactile.log_uniform_nodes(task.config["hidden"]["time_scale"], nodes[1])
    s, g = np.meshgrid(s_nodes, g_nodes, indexing="ij")
    return s.ravel(), g.ravel(), np.outer(s_w, g_w).ravel()


@dataclass(frozen=True)
class PriorAnalysis:
    """What the prior alone decides for an episode: the blind plan, the adaptive pose."""

    blind: TactilePreloadPlan
    offset: float  # the adaptive pose: best prior-averaged value, the rest adapted
    force: float
    adaptive_value: float  # the prior average of the material's best continuation


def prior_analysis(
    task: TactilePreloadTask, params: dict, nodes=(7, 5), grid=None
) -> PriorAnalysis:
    """Return the blind plan and the adaptive pose of an episode (observed quantities only)."""
    observed = observed_part(params)
    s, g, w = prior_nodes(task, nodes)
    lead = _with_material(observed, s[:, None, None, None, None], g[:, None, None, None, None])
    axes = _axes(task, {**GRID, **(grid or {})})
    values = grid_values(task, lead, axes, lead=1)  # (material, k, X, F, T)
    mean = np.tensordot(w, values, axes=1)
    materials = _with_material(observed, s, g)
    blind = _refine(task, materials, axes, mean, None, weights=w)
    adaptive = np.tensordot(w, values.max(axis=(1, 4)), axes=1)  # (X, F)
    i, j = np.unravel_index(np.argmax(adaptive), adaptive.shape)
    return PriorAnalysis(
        blind, float(axes["offset"][i]), float(axes["force"][j]), float(adaptive[i, j])
    )


def blind_plan(task: TactilePreloadTask, params: dict, nodes=(7, 5)) -> TactilePreloadPlan:
    """Return the best plan for the material prior, without touch (observed quantities only)."""
    return prior_analysis(task, params, nodes).blind


def best_continuation(
    task: TactilePreloadTask,
    params: dict,
    offset: float,
    force: float,
    from_step: int,
    weights: np.ndarray | None = None,
) -> tuple[int, float, float]:
    """Return ``(steps, T, value)``: the best lift step ``>= from_step`` and transport time.

    ``params`` holds the material (its hidden keys, e.g. an estimate) and the pose and force
    are fixed: what the clairvoyant would do from here on for that material. With ``weights``
    the hidden keys are arrays of candidate materials and the value is their weighted mean.
    """
    if weights is None:
        params = {k: float(v) for k, v in params.items()}
        lead, mean = (), (lambda v: v)
    else:
        lead = (1, 1)
        params = {k: (np.asarray(v)[:, None, None] if np.ndim(v) else v) for k, v in params.items()}
        mean = lambda v: np.tensordot(weights, v, axes=1)  # noqa: E731
    steps = np.arange(int(from_step), task.max_preload_steps + 1)
    t_low, t_high = task.action_bounds["transport_time"]
    times = np.geomspace(t_low, t_high, 48) if t_low > 0 else np.linspace(t_low, t_high, 48)
    values = mean(task.plan_value(params, offset, force, steps[:, None] * task.dt, times[None, :]))
    k, m = np.unravel_index(np.argmax(values), values.shape)
    lo, hi = times[max(m - 1, 0)], times[min(m + 1, len(times) - 1)]
    at = np.reshape(steps[k] * task.dt, lead)

    def negative(z):
        return -float(np.ravel(mean(task.plan_value(params, offset, force, at, z[0])))[0])

    res = minimize(negative, [times[m]], method="L-BFGS-B", bounds=[(lo, hi)])
    if -res.fun > values[k, m]:
        return int(steps[k]), float(res.x[0]), float(-res.fun)
    return int(steps[k]), float(times[m]), float(values[k, m])


def _noise_scale(cfg: dict, scale: float) -> float:
    """Return a reading's standard deviation: noise and quantization (floored when ideal)."""
    sigma = math.sqrt(cfg["noise"] ** 2 + cfg["resolution"] ** 2 / 12.0)
    return max(sigma, 1e-9 * scale)


def predicted_readings(
    task: TactilePreloadTask, params: dict, force: float, times, stiffness_scale, time_scale
):
    """Return the noiseless ``(indentation, radius)`` of the pads at ``times`` (s)."""
    p = _with_material(params, stiffness_scale, time_scale)
    a, k_n, _, _ = task.pad(p, force, np.asarray(times, dtype=float), 0.0 * np.asarray(times))
    return force / k_n, a


def time_identified(readings: list) -> bool:
    """Whether readings identify the time scale: some reading after the close (t > 0)."""
    return any(r["time"] > 0 for r in readings)


def fit_material(
    task: TactilePreloadTask, params: dict, force: float, readings: list
) -> tuple[float, float]:
    """Maximum-likelihood ``(stiffness scale, time scale)`` of readings taken before the lift.

    ``readings`` are physical (:meth:`~visco_gym.tasks.tactile_preload.TactilePreloadTask.
    decode_readings`); the model of a reading is the pads' indentation ``F / K_n(t)`` and
    contact radius ``a(t)`` at the commanded force, with independent Gaussian errors of the
    sensor's noise and quantization. The likelihood is maximized over the prior's box in log
    coordinates: a grid, then ``scipy.optimize.least_squares`` from its best node. With readings
    at t = 0 only the time scale is not identified and stays at the prior's median.
    """
    cfg = task.config
    sensor = cfg["sensor"]
    times = np.array([r["time"] for r in readings])
    observed = {
        "indentation": np.array([[r["indentation_1"], r["indentation_2"]] for r in readings]),
        "radius": np.array([[r["radius_1"], r["radius_2"]] for r in readings]),
    }
    sigma = {q: _noise_scale(sensor[q], task.scales[q]) for q in observed}
    (s_low, s_high), (g_low, g_high) = cfg["hidden"]["stiffness_scale"], cfg["hidden"]["time_scale"]
    box = np.log([[s_low, g_low], [s_high, g_high]])
    identified_time = time_identified(readings) and g_high > g_low

    def residuals(z):
        s, g = np.exp(z[0]), np.exp(z[1]) if identified_time else math.sqrt(g_low * g_high)
        ind, rad = predicted_readings(task, params, force, times, s, g)
        return np.concatenate(
            [
                ((observed["indentation"] - ind[:, None]) / sigma["indentation"]).ravel(),
                ((observed["radius"] - rad[:, None]) / sigma["radius"]).ravel(),
            ]
        )

    # grid over the box (one axis when the time scale is not identified)
    s_axis = np.linspace(box[0, 0], box[1, 0], 25)
    g_axis = np.linspace(box[0, 1], box[1, 1], 25) if identified_time else np.array([0.0])
    zs, zg = np.meshgrid(s_axis, g_axis, indexing="ij")
    s_grid = np.exp(zs)[..., None]
    g_grid = np.exp(zg)[..., None] if identified_time else math.sqrt(g_low * g_high)
    ind, rad = predicted_readings(task, params, force, times[None, None, :], s_grid, g_grid)
    cost = (
        ((observed["indentation"].T[:, None, None, :] - ind) / sigma["indentation"]) ** 2
        + ((observed["radius"].T[:, None, None, :] - rad) / sigma["radius"]) ** 2
    ).sum(axis=(0, -1))
    i, j = np.unravel_index(np.argmin(cost), cost.shape)
    start = np.array([s_axis[i], g_axis[j]])
    if box[1, 0] > box[0, 0]:
        lower, upper = box[0].copy(), box[1].copy()
        if not identified_time:
            lower[1], upper[1] = -1.0, 1.0  # an inert coordinate
        start = np.clip(start, lower, upper)
        fit = least_squares(
            residuals, start, bounds=(lower, upper), x_scale=1.0, xtol=1e-12, ftol=1e-12, gtol=1e-12
        )
        start = fit.x
    s_hat = float(np.exp(start[0]))
    g_hat = float(np.exp(start[1])) if identified_time else math.sqrt(g_low * g_high)
    return s_hat, g_hat


def cached_prior_analysis(task: TactilePreloadTask, params: dict, nodes=(7, 5)) -> PriorAnalysis:
    """:func:`prior_analysis`, cached on the task per observed quantities (policies share it)."""
    cache = task.__dict__.setdefault("_prior_analyses", {})
    key = (tuple(sorted(observed_part(params).items())), tuple(nodes))
    if key not in cache:
        if len(cache) >= 64:
            cache.pop(next(iter(cache)))
        cache[key] = prior_analysis(task, params, nodes)
    return cache[key]
