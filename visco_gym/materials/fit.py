"""Prony-series fits of measured relaxation and creep tests (generalized Maxwell / Kelvin).

The data are a uniaxial test: time ``t`` (s), stretch ``lambda(t) = 1 + d / L0`` and nominal
stress ``P(t) = F / A0`` (Pa). The contact model needs the small-strain *shear* relaxation
modulus ``G(t) = G_inf + sum_i G_i exp(-t / tau_i)``. The assumption that connects the two is
quasi-linear viscoelasticity (Fung) with a neo-Hookean elastic response::

    P(t) = int_0^t G(t - s) dx(s),      x(lambda) = lambda - lambda^-2,

the neo-Hookean uniaxial nominal stress ``P = mu (lambda - lambda^-2)`` with the shear modulus
``mu`` relaxing as ``G``. At small strain ``x ~ 3 eps``, so ``P ~ 3 G eps``: the linear
viscoelastic solid with ``E(t) = 3 G(t)`` (incompressible), whose shear modulus is what the
contact model takes (with the Poisson's ratio ``nu`` given). Creep is the same hereditary law
inverted, ``x(t) = int_0^t J(t - s) dP(s)``, with ``J`` the creep compliance paired with ``G``
(``int G dJ = t``).

The measured histories enter as they are (the ramp, its overshoot): Boltzmann superposition of
the piecewise-linear input, exact for each exponential (:func:`hereditary`). Given relaxation
times the stress is linear in the moduli, so a fit is nonnegative least squares over a
log-spaced grid of times (``scipy.optimize.nnls``); clusters of grid terms merge into branches;
the times are refined by variable projection (``scipy.optimize.least_squares`` over
``log tau``, the moduli solved by NNLS at each step); the number of branches is the smallest
whose held-out error is within 2 % of the best; a moving-block bootstrap of the residuals gives
each parameter's standard error.

Units are SI throughout: s, Pa, 1/Pa.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq, least_squares, nnls
from scipy.signal import lfilter

from ..model import Material

GRID_PER_DECADE = 8  # log-spaced relaxation times of the NNLS spectrum
KNOTS_PER_BLOCK = 250  # samples per doubling of the stride in a held input (see _knots)
PARSIMONY = 1.02  # a branch more must lower the held-out error by 2 %
RAMP_RESOLUTION = 20.0  # the shortest relaxation time fitted: the ramp over this
# The fits weigh absolute errors (a floor of the whole range: every sample alike), the
# maximum-likelihood fit for a sensor's additive noise: the small responses early in a ramp
# are the noisiest in relative terms, and weighing them as relative errors skewed a creep
# fit's instantaneous compliance by ~3 % (floors of 1 %, 5 %, 20 % and 100 % of the range
# tried on the synthetic tests and the VHB 4910 data; 100 % fits all best but one case).
FIT_FLOOR = 1.0
REFINE_TOLERANCE = 1e-6  # relative change of the residual at which a refinement stops
FIXED_PER_DECADE = (1.0, 1.5, 2.0)  # the fixed-time candidates' densities (see _fit)


# --- the hereditary integral ---------------------------------------------------------------------


def stretch_measure(stretch) -> np.ndarray:
    """Return ``x = lambda - lambda^-2``, the neo-Hookean uniaxial strain measure (``~3 eps``)."""
    stretch = np.asarray(stretch, dtype=float)
    return stretch - stretch**-2.0


def hereditary(t: np.ndarray, x: np.ndarray, tau) -> np.ndarray:
    """Return ``h_i(t_n) = int_0^t_n exp(-(t_n - s) / tau_i) dx(s)``, shape ``(len(t), len(tau))``.

    ``x`` is taken piecewise linear between the samples and zero before ``t[0]`` (a step to
    ``x[0]`` at ``t[0]``), so each step is exact: ``h_n = e h_(n-1) + (dx / dt) tau (1 - e)``
    with ``e = exp(-dt / tau)``. Runs of equal time steps are filtered in one
    ``scipy.signal.lfilter`` call each (a first-order recursion).
    """
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    out = np.empty((len(t), len(tau)))
    out[0] = x[0]
    if len(t) == 1:
        return out
    dt, dx = np.diff(t), np.diff(x)
    # runs of (to rounding) equal steps: their recursions have constant coefficients
    change = np.flatnonzero(np.abs(np.diff(dt)) > 1e-9 * dt[1:]) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(dt)]])
    if len(starts) > max(len(dt) // 20, 50):  # irregular sampling: a step at a time
        decay = np.exp(-dt[:, None] / tau)
        gain = -np.expm1(-dt[:, None] / tau) * tau / dt[:, None]
        for n in range(len(dt)):
            out[n + 1] = decay[n] * out[n] + gain[n] * dx[n]
        return out
    for i, tau_i in enumerate(tau):
        previous = x[0]
        for start, end in zip(starts, ends, strict=True):
            step = dt[start]
            e = math.exp(-step / tau_i)
            gain = -math.expm1(-step / tau_i) * tau_i / step
            y, _ = lfilter([gain], [1.0, -e], dx[start:end], zi=[e * previous])
            out[start + 1 : end + 1, i] = y
            previous = y[-1]
    return out


def design(t: np.ndarray, x: np.ndarray, tau, rows=None) -> np.ndarray:
    """Return the response matrix of a Prony series to the input ``x``: ``[x, h_1, ..., h_m]``.

    Column 0 is the equilibrium term's response (``x`` itself), column ``i`` branch ``i``'s
    (:func:`hereditary`); ``rows`` picks samples (after the integral over every sample).
    """
    h = hereditary(t, x, tau)
    columns = np.column_stack([x, h])
    return columns if rows is None else columns[rows]


# --- results -------------------------------------------------------------------------------------


@dataclass
class PronyFit:
    """A fitted Prony series and how well it fits.

    ``kind`` is ``"relaxation"`` (``G(t) = G_inf + sum G_i exp(-t / tau_i)``, Pa) or ``"creep"``
    (``J(t) = J_0 + sum J_i (1 - exp(-t / tau_i))``, 1/Pa, retardation times). ``equilibrium``
    is ``G_inf`` or ``J_0``, ``moduli`` the ``G_i`` or ``J_i``, ``times`` the ``tau_i`` (s), each
    with its bootstrap standard error (NaN when no bootstrap ran). ``spectrum`` is the NNLS
    solution on the grid of times (``(times, moduli)``), ``predicted`` the fitted response at
    every sample.
    """

    kind: str
    equilibrium: float
    moduli: np.ndarray
    times: np.ndarray
    rms_relative_error: float
    rms_relative_error_after_fit_window: float | None
    hold_start: float
    spectrum: tuple[np.ndarray, np.ndarray]
    predicted: np.ndarray
    held_out: dict = field(default_factory=dict)  # candidate -> held-out RMS relative error
    chosen: str = ""  # the candidate the held-out error chose
    equilibrium_std: float = math.nan
    moduli_std: np.ndarray | None = None
    times_std: np.ndarray | None = None

    @property
    def branches(self) -> int:
        """Return the number of exponential terms."""
        return len(self.times)

    def relaxation(self) -> tuple[float, np.ndarray, np.ndarray]:
        """Return ``(G_inf, G_i, tau_i)`` of the shear relaxation modulus (Pa, Pa, s).

        A creep fit is converted exactly (:func:`relaxation_from_creep`).
        """
        if self.kind == "relaxation":
            return self.equilibrium, self.moduli, self.times
        return relaxation_from_creep(self.equilibrium, self.moduli, self.times)

    def material(self, nu: float = 0.48, name: str = "fitted") -> Material:
        """Return the fitted shear relaxation modulus as a :class:`~visco_gym.model.Material`."""
        g_inf, g, tau = self.relaxation()
        if not g_inf > 0:
            raise ValueError(
                "the fit has no equilibrium modulus (G_inf = 0): the data do not show where "
                "the relaxation ends; a longer hold is needed"
            )
        return Material.from_shear(g_inf, g, tau, nu, name)


def relaxation_modulus(g_inf: float, g, tau, t) -> np.ndarray:
    """Return ``G(t) = G_inf + sum G_i exp(-t / tau_i)`` (Pa) at times ``t`` (s)."""
    t = np.asarray(t, dtype=float)
    return g_inf + np.sum(np.asarray(g) * np.exp(-t[..., None] / np.asarray(tau)), axis=-1)


def creep_compliance(j_0: float, j, tau, t) -> np.ndarray:
    """Return ``J(t) = J_0 + sum J_i (1 - exp(-t / tau_i))`` (1/Pa) at times ``t`` (s)."""
    t = np.asarray(t, dtype=float)
    return j_0 - np.sum(np.asarray(j) * np.expm1(-t[..., None] / np.asarray(tau)), axis=-1)


def shear_creep_compliance(material: Material, t) -> np.ndarray:
    """Return the shear creep compliance (1/Pa) of a material: ``2 (1 + nu)`` times its ``J(t)``.

    :meth:`Material.creep_compliance` is the Young's-modulus compliance; a shear fit pairs
    with ``J_G = 2 (1 + nu) J_E`` (the moduli scale together, the times do not change).
    """
    return 2.0 * (1.0 + material.nu) * material.creep_compliance(t)


def relaxation_from_creep(j_0: float, j, tau) -> tuple[float, np.ndarray, np.ndarray]:
    """Return ``(G_inf, G_i, tau_i)`` of the relaxation modulus paired with a creep compliance.

    ``J(t) = J_0 + sum J_k (1 - exp(-t / theta_k))``; in Laplace form
    ``s J(s) = J_0 + sum J_k rho_k / (rho_k + s)`` (``rho_k = 1 / theta_k``) and
    ``s G(s) = 1 / (s J(s))``. The relaxation rates are the roots ``r`` of ``s J(-r) = 0``, one
    between consecutive retardation rates and one above the largest (``J_0 > 0``); the residues
    give ``G_i = 1 / (r_i sum_k J_k rho_k / (rho_k - r_i)^2)``, and ``G_inf = 1 / (J_0 + sum J_k)``.
    Exact: ``G(0) = 1 / J_0``.
    """
    j = np.asarray(j, dtype=float)
    rho = 1.0 / np.asarray(tau, dtype=float)
    order = np.argsort(rho)
    j, rho = j[order], rho[order]
    if not j_0 > 0:
        raise ValueError(f"a creep compliance needs J_0 > 0 (an instantaneous response), got {j_0}")

    def s_j(r: float) -> float:  # s J(s) at s = -r
        return j_0 + float(np.sum(j * rho / (rho - r)))

    edges = [*rho.tolist(), math.inf]
    rates = []
    for lo, hi in itertools.pairwise(edges):
        a = np.nextafter(lo, math.inf)
        b = np.nextafter(hi, -math.inf) if math.isfinite(hi) else 2.0 * lo
        while not math.isfinite(hi) and s_j(b) < 0:  # above the largest rate: -> J_0 > 0
            b *= 2.0
        rates.append(brentq(s_j, a, b, xtol=1e-300, rtol=4 * np.finfo(float).eps))
    rates = np.array(rates)
    g = 1.0 / (rates * np.sum(j * rho / (rho - rates[:, None]) ** 2, axis=1))
    return 1.0 / (j_0 + float(j.sum())), g, 1.0 / rates


# --- fitting -------------------------------------------------------------------------------------


def _hold_start(t: np.ndarray, driver: np.ndarray) -> float:
    """Return when the held input is reached: the first time it is within 1 % of its hold."""
    final = float(np.median(driver[len(driver) * 9 // 10 :]))
    reached = np.flatnonzero(np.abs(driver) >= 0.99 * abs(final))
    return float(t[reached[0]]) if reached.size else float(t[0])


def _knots(t: np.ndarray, dense_until: float, per_block: int = KNOTS_PER_BLOCK) -> np.ndarray:
    """Return the samples a fit works on: every one until ``dense_until``, then sparser.

    After ``dense_until`` (the ramp and its overshoot are over, the input is held) the stride
    doubles every ``per_block`` samples, so the knots are about log-spaced in time, and the
    steps are uniform within a block (one ``lfilter`` run each). The input is linear between
    knots: the held input's noise is averaged away, nothing else changes.
    """
    n = len(t)
    dense = int(np.searchsorted(t, dense_until, side="right"))
    index, i, stride = list(range(min(dense, n))), max(dense, 1) - 1, 1
    while True:
        stride *= 2
        block = range(i + stride, min(i + stride * (per_block + 1), n), stride)
        index.extend(block)
        if not block or block[-1] + stride >= n:
            break
        i = block[-1]
    if index[-1] != n - 1:
        index.append(n - 1)
    return np.unique(np.array(index))


def _solve_moduli(columns: np.ndarray, target: np.ndarray, weight: np.ndarray):
    """Nonnegative least squares of weighted rows, the columns scaled to unit norm."""
    a = columns * weight[:, None]
    norm = np.linalg.norm(a, axis=0)
    norm[norm == 0] = 1.0
    coefficients, _ = nnls(a / norm, target * weight, maxiter=50 * a.shape[1])
    return coefficients / norm


def _clusters(grid: np.ndarray, moduli: np.ndarray) -> list[float]:
    """Merge runs of neighbouring nonzero grid terms into branches: their weighted log-mean time."""
    times, run = [], []
    for tau, modulus in zip(grid, moduli, strict=True):
        if modulus > 0:
            run.append((tau, modulus))
            continue
        if run:
            times.append(_merged_time(run))
            run = []
    if run:
        times.append(_merged_time(run))
    return times


def _merged_time(run) -> float:
    taus, moduli = np.array(run).T
    return float(np.exp(np.sum(moduli * np.log(taus)) / np.sum(moduli)))


def _fewer(times: list[float], count: int) -> list[float]:
    """Merge the two closest times (in log) until ``count`` remain (geometric means)."""
    times = sorted(times)
    while len(times) > count:
        gaps = np.diff(np.log(times))
        i = int(np.argmin(gaps))
        times[i : i + 2] = [math.sqrt(times[i] * times[i + 1])]
    return times


def relative_weight(y: np.ndarray, floor: float = 0.01) -> np.ndarray:
    """Return ``1 / |y|`` (relative errors), floored at ``floor`` times the largest ``|y|``.

    The reported errors (and the plot's residuals) use 1 % (the ramp's first samples, near
    zero, would weigh without bound); the fits ``FIT_FLOOR``.
    """
    return 1.0 / np.maximum(np.abs(y), floor * float(np.max(np.abs(y))))


class _Problem:
    """One fit's data: the input, the measured response, its weights, the rows used."""

    def __init__(self, t, x, y, tau_bounds, columns):
        self.t, self.x, self.y = t, x, y
        self._columns = columns
        self.weight = relative_weight(y, FIT_FLOOR)
        self.relative = relative_weight(y)
        self.log_bounds = np.log(tau_bounds)

    def columns(self, tau, rows=None):
        return self._columns(self.t, self.x, tau, rows)

    def solve(self, tau, rows):
        """Return the moduli (equilibrium first) for times ``tau`` on ``rows``."""
        return _solve_moduli(self.columns(tau, rows), self.y[rows], self.weight[rows])

    def refine(self, tau, rows, target=None):
        """Variable projection: the times minimizing the weighted residual on ``rows``."""
        y = self.y[rows] if target is None else target

        def residual(log_tau):
            a = self.columns(np.exp(log_tau), rows)
            coefficients = _solve_moduli(a, y, self.weight[rows])
            return (a @ coefficients - y) * self.weight[rows]

        start = np.clip(np.log(tau), self.log_bounds[0] + 1e-9, self.log_bounds[1] - 1e-9)
        result = least_squares(
            residual, start, bounds=tuple(self.log_bounds), x_scale=1.0, ftol=REFINE_TOLERANCE
        )
        return np.sort(np.exp(result.x))

    def rms(self, coefficients, tau, rows) -> float:
        """Return the RMS relative error on ``rows`` (the held-out score, as reported)."""
        predicted = self.columns(tau, rows) @ coefficients
        return float(np.sqrt(np.mean(((predicted - self.y[rows]) * self.relative[rows]) ** 2)))


def _series(t, stretch, stress) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return a test's three series as float arrays, or the ValueError naming what is wrong."""
    named = {"t": t, "stretch": stretch, "stress": stress}
    out = {}
    for name, values in named.items():
        try:
            a = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be numbers, got {values!r}") from None
        if a.ndim != 1 or a.size < 20:
            raise ValueError(f"{name} must be a 1-D series of at least 20 samples, got {a.shape}")
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise ValueError(f"{name}[{bad[0]}] is {a[bad[0]]}: every sample must be finite")
        out[name] = a
    if not (len(out["t"]) == len(out["stretch"]) == len(out["stress"])):
        raise ValueError(
            f"t, stretch and stress must have one length, got "
            f"{len(out['t'])}, {len(out['stretch'])}, {len(out['stress'])}"
        )
    steps = np.flatnonzero(np.diff(out["t"]) <= 0)
    if steps.size:
        k = steps[0] + 1
        raise ValueError(f"t must increase, but t[{k}] = {out['t'][k]} after {out['t'][k - 1]}")
    low = np.flatnonzero(out["stretch"] <= 0)
    if low.size:
        raise ValueError(f"stretch[{low[0]}] is {out['stretch'][low[0]]}: a stretch is > 0")
    if not np.any(out["stress"]):
        raise ValueError("stress is zero at every sample: nothing to fit")
    return out["t"], out["stretch"], out["stress"]


def _fit(kind, t, x, y, columns, *, fit_until, max_branches, bootstrap, seed, hold_start):
    if fit_until is not None and not (t[0] < fit_until <= t[-1]):
        raise ValueError(
            f"fit_until must lie within the data ({t[0]} .. {t[-1]} s), got {fit_until}"
        )
    if fit_until is not None and fit_until <= 2.0 * hold_start:
        raise ValueError(
            f"fit_until must leave some of the hold to fit: after {2.0 * hold_start:g} s (twice "
            f"the time the input reaches its hold, {hold_start:g} s), got {fit_until}"
        )
    if not (isinstance(max_branches, int) and 1 <= max_branches <= 20):
        raise ValueError(f"max_branches must be an integer in 1 .. 20, got {max_branches!r}")
    if not (isinstance(bootstrap, int) and bootstrap >= 0):
        raise ValueError(f"bootstrap must be an integer >= 0, got {bootstrap!r}")
    end = t[-1] if fit_until is None else fit_until
    span = end - t[0]
    steps = np.diff(t)
    # the shortest time a test resolves: a twentieth of its ramp (faster branches show only
    # through G tau, their modulus unidentified), and never below the sampling interval
    shortest = max(float(np.median(steps)), hold_start / RAMP_RESOLUTION, 1e-6 * span)
    tau_bounds = (shortest, 3.0 * span)
    decades = np.log10(tau_bounds[1] / tau_bounds[0])
    grid = np.geomspace(*tau_bounds, int(decades * GRID_PER_DECADE) + 1)
    knots = _knots(t, 3.0 * hold_start)
    problem = _Problem(t[knots], x[knots], y[knots], tau_bounds, columns)
    rows = np.flatnonzero(t[knots] <= end)
    spectrum = problem.solve(grid, rows)
    candidates = _clusters(grid, spectrum[1:]) or [math.sqrt(tau_bounds[0] * tau_bounds[1])]
    # held out: the latest 20 % of the knots (about the last fifth of log time: how the fit
    # extrapolates) and every third block of ten before them (how it interpolates)
    block = (np.arange(len(rows)) * 50) // len(rows)
    held = (block >= 40) | (block % 3 == 2)
    train, test = rows[~held], rows[held]
    # two families compete: the NNLS clusters refined (a few free times, for a spectrum of
    # distinct branches), and fixed times evenly spaced in log time (Park & Schapery's
    # collocation, for a broad spectrum such as an elastomer's, which they extrapolate better)
    held_out, fitted, sizes = {}, {}, {}
    for count in range(1, min(len(candidates), max_branches) + 1):
        fitted[f"{count} free"] = problem.refine(_fewer(candidates, count), train)
    for per_decade in FIXED_PER_DECADE:
        fitted[f"{per_decade:g} per decade"] = np.geomspace(
            *tau_bounds, max(round(decades * per_decade), 1) + 1
        )
    for name, tau in fitted.items():
        coefficients = problem.solve(tau, train)
        held_out[name] = problem.rms(coefficients, tau, test)
        sizes[name] = int(np.count_nonzero(coefficients[1:]))
    admissible = {n: e for n, e in held_out.items() if 0 < sizes[n] <= max_branches}
    best = min(admissible.values())
    chosen = min(
        (name for name, e in admissible.items() if e <= PARSIMONY * best),
        key=lambda name: (sizes[name], held_out[name]),
    )
    tau = fitted[chosen]
    if chosen.endswith("free"):
        tau = problem.refine(tau, rows)
    coefficients = problem.solve(tau, rows)
    keep = np.concatenate([[True], coefficients[1:] > 0])  # a branch the data set to zero
    tau, coefficients = tau[keep[1:]], coefficients[keep]
    predicted = columns(t, x, tau) @ coefficients  # every sample, the input as measured
    relative = (predicted - y) * relative_weight(y)
    hold, window = t >= hold_start, t <= end
    after = None
    if fit_until is not None:
        later = t > fit_until
        after = float(np.sqrt(np.mean(relative[later] ** 2)))
    fit = PronyFit(
        kind,
        float(coefficients[0]),
        coefficients[1:],
        tau,
        float(np.sqrt(np.mean(relative[hold & window] ** 2))),
        after,
        hold_start,
        (grid, spectrum[1:]),
        predicted,
        held_out,
        chosen,
    )
    if bootstrap:
        _bootstrap(fit, problem, rows, coefficients, tau, bootstrap, seed)
    return fit


def _bootstrap(fit: PronyFit, problem: _Problem, rows, coefficients, tau, replicates, seed):
    """Moving-block bootstrap of the weighted residuals: each parameter's standard error.

    Blocks of ~1/20 of the fitted rows (residuals of neighbouring samples correlate: the force
    oscillates after the ramp, drifts with temperature) are drawn with replacement onto the
    fitted curve and the curve refitted from the fit's own times (free times refined again;
    fixed times stay, their standard error 0).
    """
    free = fit.chosen.endswith("free")
    rng = np.random.default_rng(seed)
    fitted = problem.columns(tau, rows) @ coefficients
    weighted = (problem.y[rows] - fitted) * problem.weight[rows]
    n = len(rows)
    size = max(n // 20, 1)
    draws = []
    for _ in range(replicates):
        starts = rng.integers(0, n - size + 1, -(-n // size))
        resampled = np.concatenate([weighted[s : s + size] for s in starts])[:n]
        target = fitted + resampled / problem.weight[rows]
        times = problem.refine(tau, rows, target) if free else tau
        moduli = _solve_moduli(problem.columns(times, rows), target, problem.weight[rows])
        draws.append(np.concatenate([moduli, times]))
    draws = np.array(draws)
    std = draws.std(axis=0, ddof=1) if replicates > 1 else np.full(draws.shape[1], math.nan)
    m = len(tau)
    times_std = std[m + 1 :] if free else np.zeros(m)  # fixed times: exactly, by design
    fit.equilibrium_std, fit.moduli_std, fit.times_std = float(std[0]), std[1 : m + 1], times_std


def fit_relaxation(
    t,
    stretch,
    stress,
    *,
    fit_until: float | None = None,
    max_branches: int = 10,
    bootstrap: int = 0,
    seed: int = 0,
) -> PronyFit:
    """Fit the shear relaxation modulus ``G(t)`` to a relaxation test under its measured stretch.

    Parameters
    ----------
    t : array_like
        Sample times (s), increasing.
    stretch : array_like
        Stretch ``lambda = 1 + d / L0`` at each sample (the ramp and any overshoot as measured).
    stress : array_like
        Nominal stress ``F / A0`` (Pa).
    fit_until : float, optional
        Fit only the samples up to this time (s); the error after it is then a prediction.
    max_branches : int
        The most Maxwell branches considered; the held-out error chooses among ``1 ..``.
    bootstrap : int
        Moving-block bootstrap replicates for the standard errors (0: none).
    seed : int
        Seed of the bootstrap's draws.

    Returns
    -------
    PronyFit
        ``G_inf``, ``G_i`` (Pa) and ``tau_i`` (s); the RMS relative error of the stress over the
        hold (from when the stretch is held to within 1 %).
    """
    t, stretch, stress = _series(t, stretch, stress)
    x = stretch_measure(stretch)
    start = _hold_start(t, x)
    return _fit(
        "relaxation",
        t,
        x,
        stress,
        design,
        fit_until=fit_until,
        max_branches=max_branches,
        bootstrap=bootstrap,
        seed=seed,
        hold_start=start,
    )


def fit_creep(
    t,
    stretch,
    stress,
    *,
    fit_until: float | None = None,
    max_branches: int = 10,
    bootstrap: int = 0,
    seed: int = 0,
) -> PronyFit:
    """Fit the shear creep compliance ``J(t)`` to a creep test under its measured stress.

    The strain measure ``x = lambda - lambda^-2`` is the response and the nominal stress the
    input: ``x(t) = J_0 P(t) + sum J_i (P(t) - h_i(t))`` with ``h_i`` the stress's hereditary
    integral at retardation time ``tau_i``. Parameters as :func:`fit_relaxation`; the error
    is the strain's, over the hold of the stress. ``PronyFit.material`` converts the fit to
    the relaxation modulus exactly.
    """
    t, stretch, stress = _series(t, stretch, stress)
    return _fit(
        "creep",
        t,
        stress,
        stretch_measure(stretch),
        creep_design,
        fit_until=fit_until,
        max_branches=max_branches,
        bootstrap=bootstrap,
        seed=seed,
        hold_start=_hold_start(t, stress),
    )


def creep_design(t: np.ndarray, stress: np.ndarray, tau, rows=None) -> np.ndarray:
    """Return the response matrix of a creep compliance to the stress ``P``: ``[P, P - h_i]``.

    Column 0 is the instantaneous compliance's response, column ``i`` a unit Kelvin element's
    of retardation time ``tau_i`` (``int (1 - exp(-(t - s) / tau_i)) dP(s)``).
    """
    h = hereditary(t, stress, tau)
    columns = np.column_stack([stress, stress[:, None] - h])
    return columns if rows is None else columns[rows]
