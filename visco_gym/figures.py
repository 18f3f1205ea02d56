"""The paper's simulated figures (Figs. 2, 4-10), regenerated from :mod:`visco_gym.model`.

Each ``fig*`` function returns a :class:`Figure`: plain data (panels of labelled series with
units), computed without matplotlib. :func:`render` draws one as PNG and writes the plotted
series as CSV; :func:`write_all` does every figure (``visco-gym figures``).

Parameters not given by the paper are chosen here and stated in each figure's title or note:
the centred two-finger grasp (X = 0) for the time plots, the times and forces sampled, and
``loaded`` for the viscosity-mismatch case of Fig. 10.
"""

from __future__ import annotations

import csv
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar

from .model import VHB4910, instantaneous_elastic
from .model._checks import creep_definition
from .model.cases import single_finger, three_finger, two_finger

G_LABELS = (
    ("G1", "G$_1$ (geometric mean)"),
    ("G2", "G$_2$ (weakest directions)"),
    ("G3", "G$_3$ (force/moment balance)"),
)
K_LABELS = (
    ("K_n", "K$_n$ (N/m)"),
    ("K_t", "K$_t$ (N/m)"),
    ("K_m", "K$_m$ (N m/rad)"),
)


@dataclass
class Panel:
    """One axes: named series sharing an x quantity."""

    name: str  # short, for the CSV ("G1", "K_t")
    ylabel: str
    series: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)


@dataclass
class Figure:
    """Data of one paper figure."""

    key: str  # file stem, e.g. "fig06a"
    title: str
    xlabel: str
    xname: str  # column name in the CSV, with unit
    panels: list[Panel]
    note: str = ""


LOADING_PHRASE = {"loaded": "tangential and torsional loads", "normal": "normal load only"}


def _times(t_max: float = 10.0, n: int = 201) -> np.ndarray:
    return np.linspace(0.0, t_max, n)


def _metric_panels(
    series: dict[str, tuple[np.ndarray, tuple[np.ndarray, ...]]], labels=G_LABELS
) -> list[Panel]:
    """Turn ``{label: (x, (m1, m2, m3))}`` into three panels, one per metric."""
    panels = [Panel(name, ylabel) for name, ylabel in labels]
    for label, (x, values) in series.items():
        for panel, y in zip(panels, values, strict=True):
            panel.series[label] = (x, np.asarray(y))
    return panels


# --- Section II ---------------------------------------------------------------------------------


def fig02(creep: str = "exact") -> Figure:
    """Fig. 2: g(t) for several viscosity coefficients gamma (Eq. 11)."""
    t = _times(20.0, 401)
    panel = Panel("g", "g(t)")
    for gamma in (0.25, 0.5, 1.0, 2.0, 4.0):
        panel.series[f"gamma = {gamma:g}"] = (t, VHB4910.scaled(gamma).g(t, creep))
    return Figure(
        "fig02", "Fig. 2: viscoelastic effect function g(t), VHB 4910", "t (s)", "t_s", [panel]
    )


# --- Section III-A: single finger ---------------------------------------------------------------

FORCES = (2.0, 5.0, 8.0, 11.0)


def fig04a(creep: str = "exact") -> Figure:
    """Fig. 4(a): K_n, K_t, K_m under tangential and torsional load, several normal forces."""
    t = _times()
    series = {f"F_n = {f:g} N": (t, single_finger(t, f, "loaded", creep=creep)) for f in FORCES}
    return Figure(
        "fig04a",
        "Fig. 4(a): contact stiffness under load, flat object",
        "t (s)",
        "t_s",
        _metric_panels(series, K_LABELS),
    )


def fig04b(creep: str = "exact") -> Figure:
    """Fig. 4(b): the same for several object curvatures R_b / R_f (F_n = 5 N)."""
    t = _times()
    r_f = 0.1
    series = {}
    for ratio in (-10.0, -3.0, np.inf, 3.0, 1.0):
        label = "flat" if np.isinf(ratio) else f"R_b/R_f = {ratio:g}"
        series[label] = (t, single_finger(t, 5.0, "loaded", r_f=r_f, r_b=ratio * r_f, creep=creep))
    return Figure(
        "fig04b",
        "Fig. 4(b): contact stiffness under load, curved objects (F_n = 5 N)",
        "t (s)",
        "t_s",
        _metric_panels(series, K_LABELS),
        note="R_b < 0 concave, R_b > 0 convex",
    )


def fig05(creep: str = "exact") -> Figure:
    """Fig. 5: K_t and K_m growing under normal force only (Eqs. 19-20)."""
    t = _times()
    series = {f"F_n = {f:g} N": (t, single_finger(t, f, "normal", creep=creep)[1:]) for f in FORCES}
    return Figure(
        "fig05",
        "Fig. 5: stiffness enhancement under normal force only",
        "t (s)",
        "t_s",
        _metric_panels(series, K_LABELS[1:]),
    )


# --- Section III-B: two fingers -----------------------------------------------------------------


def _fig06(loading: str, key: str, creep: str) -> Figure:
    t = _times()
    series = {f"F_n = {f:g} N": (t, two_finger(0.0, t, f, loading, creep=creep)) for f in FORCES}
    what = LOADING_PHRASE[loading]
    return Figure(
        key,
        f"Fig. 6({key[-1]}): two-finger grasp metrics over time, {what} (X = 0)",
        "t (s)",
        "t_s",
        _metric_panels(series),
    )


def fig06a(creep: str = "exact") -> Figure:
    """Fig. 6(a): two-finger G1-G3 over time with tangential and torsional loads."""
    return _fig06("loaded", "fig06a", creep)


def fig06b(creep: str = "exact") -> Figure:
    """Fig. 6(b): two-finger G1-G3 over time under normal load only."""
    return _fig06("normal", "fig06b", creep)


def fig07a(creep: str = "exact") -> Figure:
    """Fig. 7(a): two-finger G1-G3 against normal force at fixed times (normal load only)."""
    f = np.linspace(1.0, 15.0, 141)
    series = {
        f"t = {t:g} s": (f, two_finger(0.0, t, f, "normal", creep=creep))
        for t in (0.0, 0.5, 2.0, 10.0)
    }
    return Figure(
        "fig07a",
        "Fig. 7(a): two-finger metrics against normal force, normal load only (X = 0)",
        "F_n (N)",
        "F_n_N",
        _metric_panels(series),
    )


def fig07b(creep: str = "exact") -> Figure:
    """Fig. 7(b): two-finger G1-G3 over time for several viscosities (normal load only)."""
    t = _times(20.0, 401)
    series = {
        f"gamma = {g:g}": (t, two_finger(0.0, t, 5.0, "normal", creep=creep, gamma=g))
        for g in (0.25, 1.0, 4.0)
    }
    return Figure(
        "fig07b",
        "Fig. 7(b): two-finger metrics for several viscosities, normal load only (F_n = 5 N)",
        "t (s)",
        "t_s",
        _metric_panels(series),
    )


SNAPSHOTS = (0.0, 0.2, 1.0, 5.0, 20.0)


def _fig08(loading: str, key: str, creep: str) -> Figure:
    x = np.linspace(0.0, 0.04, 161)
    series = {
        f"t = {t:g} s": (1e3 * x, two_finger(x, t, 5.0, loading, creep=creep)) for t in SNAPSHOTS
    }
    what = LOADING_PHRASE[loading]
    return Figure(
        key,
        f"Fig. 8({key[-1]}): two-finger metrics against offset X, {what} (F_n = 5 N)",
        "offset X (mm)",
        "X_mm",
        _metric_panels(series),
    )


def fig08a(creep: str = "exact") -> Figure:
    """Fig. 8(a): two-finger G1-G3 against the offset X, loaded."""
    return _fig08("loaded", "fig08a", creep)


def fig08b(creep: str = "exact") -> Figure:
    """Fig. 8(b): two-finger G1-G3 against the offset X, normal force only."""
    return _fig08("normal", "fig08b", creep)


# --- Section III-C: three fingers ---------------------------------------------------------------

THETA = np.linspace(0.05, np.pi / 2, 301)


def _fig09(loading: str, key: str, creep: str) -> Figure:
    series = {
        f"t = {t:g} s": (np.degrees(THETA), three_finger(THETA, t, 5.0, loading, creep=creep))
        for t in SNAPSHOTS
    }
    what = LOADING_PHRASE[loading]
    return Figure(
        key,
        f"Fig. 9({key[-1]}): three-finger metrics against theta, {what} (F_n = 5 N)",
        "theta (deg)",
        "theta_deg",
        _metric_panels(series),
        note="all peak at theta = 60 deg",
    )


def fig09a(creep: str = "exact") -> Figure:
    """Fig. 9(a): three-finger G1-G3 against theta, loaded."""
    return _fig09("loaded", "fig09a", creep)


def fig09b(creep: str = "exact") -> Figure:
    """Fig. 9(b): three-finger G1-G3 against theta, normal load only."""
    return _fig09("normal", "fig09b", creep)


def _mismatch_materials(gamma: float, creep: str):
    elastic = instantaneous_elastic(VHB4910, creep)
    return (VHB4910.scaled(gamma), elastic, elastic)


def fig10a(creep: str = "exact") -> Figure:
    """Fig. 10(a): viscosity mismatch (fingertip 1 VHB 4910, 2-3 elastic): G1-G3 against theta."""
    mats = _mismatch_materials(1.0, creep)
    series = {
        f"t = {t:g} s": (
            np.degrees(THETA),
            three_finger(THETA, t, 5.0, "loaded", materials=mats, creep=creep),
        )
        for t in SNAPSHOTS
    }
    return Figure(
        "fig10a",
        "Fig. 10(a): viscosity mismatch, three-finger metrics against theta (loaded, F_n = 5 N)",
        "theta (deg)",
        "theta_deg",
        _metric_panels(series),
        note="fingertip 1 VHB 4910; fingertips 2-3 elastic with E(0) of VHB 4910",
    )


def optimal_theta(
    t, metric: int, gamma: float = 1.0, creep: str = "exact", loading: str = "loaded"
) -> float:
    """Return the theta (rad) maximising ``G{metric+1}`` in the mismatch case at time ``t``.

    A grid over (0, pi/2] brackets the maximum, then a bounded scalar search refines it.
    """
    mats = _mismatch_materials(gamma, creep)
    values = three_finger(THETA, t, 5.0, loading, materials=mats, creep=creep)[metric]
    i = int(np.argmax(values))
    lo, hi = THETA[max(i - 1, 0)], THETA[min(i + 1, THETA.size - 1)]
    res = minimize_scalar(
        lambda th: -float(three_finger(th, t, 5.0, loading, materials=mats, creep=creep)[metric]),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-7},
    )
    return float(res.x)


def fig10b(creep: str = "exact") -> Figure:
    """Fig. 10(b): the optimal theta over time for several viscosities of fingertip 1."""
    t = np.concatenate([[0.0], np.logspace(-2, np.log10(20.0), 40)])
    panels = [
        Panel(name, f"optimal theta for {label.split(' ')[0]} (deg)") for name, label in G_LABELS
    ]
    for gamma in (0.25, 1.0, 4.0):
        for metric, panel in enumerate(panels):
            best = [np.degrees(optimal_theta(ti, metric, gamma, creep)) for ti in t]
            panel.series[f"gamma = {gamma:g}"] = (t, np.array(best))
    return Figure(
        "fig10b",
        "Fig. 10(b): optimal theta over time, viscosity mismatch (loaded, F_n = 5 N)",
        "t (s)",
        "t_s",
        panels,
        note="60 deg is the symmetric grasp",
    )


FIGURES: dict[str, Callable[[str], Figure]] = {
    f.__name__: f
    for f in (
        fig02,
        fig04a,
        fig04b,
        fig05,
        fig06a,
        fig06b,
        fig07a,
        fig07b,
        fig08a,
        fig08b,
        fig09a,
        fig09b,
        fig10a,
        fig10b,
    )
}


# --- output -------------------------------------------------------------------------------------


def write_csv(figure: Figure, path: Path) -> None:
    """Long-format CSV: one row per plotted point (panel, series, x, y)."""
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["panel", "ylabel", "series", figure.xname, "y"])
        for panel in figure.panels:
            for label, (x, y) in panel.series.items():
                for xi, yi in zip(x, y, strict=True):
                    writer.writerow([panel.name, panel.ylabel, label, f"{xi:.10g}", f"{yi:.10g}"])


def render(figure: Figure, out_dir: Path, creep: str) -> tuple[Path, Path]:
    """Draw ``figure`` to ``out_dir/<key>.png`` and write ``out_dir/<key>.csv``."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise RuntimeError("plotting needs matplotlib: pip install 'visco-gym[plots]'") from exc

    n = len(figure.panels)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.6), squeeze=False, constrained_layout=True)
    for ax, panel in zip(axes[0], figure.panels, strict=True):
        for label, (x, y) in panel.series.items():
            ax.plot(x, y, label=label, lw=1.6)
        ax.set_xlabel(figure.xlabel)
        ax.set_ylabel(panel.ylabel)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8, frameon=False)
    subtitle = f"creep definition: {creep}" + (f"; {figure.note}" if figure.note else "")
    fig.suptitle(f"{figure.title}\n{subtitle}", fontsize=10)
    png, csv_path = out_dir / f"{figure.key}.png", out_dir / f"{figure.key}.csv"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    write_csv(figure, csv_path)
    return png, csv_path


def write_all(
    out_dir, creep: str = "exact", only=None, progress: Callable[[str], None] | None = None
) -> list[Path]:
    """Regenerate every figure (or those named in ``only``) into ``out_dir``; returns the paths."""
    creep = creep_definition(creep)
    names = list(FIGURES) if not only else list(only)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figure(s) {unknown}; choose from {list(FIGURES)}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in names:
        if progress:
            progress(name)
        paths.extend(render(FIGURES[name](creep), out_dir, creep))
    return paths
