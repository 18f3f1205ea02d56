"""``visco-gym fit-material``: a measured test file to a material YAML every environment takes.

Read the file (:func:`~visco_gym.materials.reader.read_test`), turn displacement and force into
stretch ``lambda = 1 + d / L0`` and nominal stress ``P = F / A0``, fit the test
(:func:`~visco_gym.materials.fit.fit_relaxation` or :func:`~visco_gym.materials.fit.fit_creep`),
and write the shear moduli with their provenance. A fit that is not a finite, positive material
is an error; nothing is written then.
"""

from __future__ import annotations

import datetime
import math
import time
from pathlib import Path

import numpy as np
import yaml

from .fit import (
    PronyFit,
    fit_creep,
    fit_relaxation,
    relative_weight,
    relaxation_modulus,
    stretch_measure,
)
from .reader import parse_units, read_test

TESTS = ("relaxation", "creep")


def _positive(name: str, value) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def fit_file(
    path,
    test: str,
    columns=("time", "displacement", "force"),
    units=("s", "mm", "N"),
    length: float = 0.0,
    area: float = 0.0,
    nu: float = 0.48,
    fit_until: float | None = None,
    max_branches: int = 10,
    bootstrap: int = 20,
    seed: int = 0,
    name: str | None = None,
) -> tuple[PronyFit, dict, dict, tuple]:
    """Fit one test file; return ``(fit, material mapping, summary, (t, response))``.

    ``length`` is the gauge length ``L0`` (m), ``area`` the cross-section ``A0`` (m^2); see
    :func:`~visco_gym.materials.reader.read_test` for ``columns`` and ``units``. The material
    mapping is :meth:`visco_gym.model.Material.from_dict`'s shear form with a ``provenance``
    entry (the source, the test, the held stretch, the fit's errors and standard errors).
    """
    if test not in TESTS:
        raise ValueError(f"test must be one of {', '.join(TESTS)}, got {test!r}")
    length, area = _positive("length", length), _positive("area", area)
    if not (isinstance(nu, int | float) and 0.0 < nu < 0.5):
        raise ValueError(f"nu must lie in (0, 0.5), got {nu!r}")
    start = time.perf_counter()
    data = read_test(path, columns, units)
    stretch = 1.0 + data.displacement / length
    stress = data.force / area
    fitter = fit_relaxation if test == "relaxation" else fit_creep
    fit = fitter(
        data.time,
        stretch,
        stress,
        fit_until=fit_until,
        max_branches=max_branches,
        bootstrap=bootstrap,
        seed=seed,
    )
    label = name or f"{Path(path).stem} ({test} fit)"
    # a Material checks every modulus and time finite and > 0: a NaN material is never written
    fit.material(nu, label)
    g_inf, g, tau = fit.relaxation()
    held = float(np.median(stretch[data.time >= fit.hold_start]))
    errors = {
        "rms_relative_error": round(fit.rms_relative_error, 6),
        "rms_relative_error_after_fit_window": (
            None
            if fit.rms_relative_error_after_fit_window is None
            else round(fit.rms_relative_error_after_fit_window, 6)
        ),
    }
    std = {}
    if fit.moduli_std is not None:
        std = {"relaxation_times_std": [float(x) for x in fit.times_std]}
        if fit.kind == "relaxation":
            std["s_inf_std"] = float(fit.equilibrium_std)
            std["s_std"] = [float(x) for x in fit.moduli_std]
    mapping = {
        "name": label,
        "nu": float(nu),
        "s_inf": float(g_inf),
        "s": [float(x) for x in g],
        "tau": [float(x) for x in tau],
        "provenance": {
            "source": str(Path(path).name),
            "test": test,
            "stretch": round(held, 4),
            "gauge_length_m": length,
            "area_m2": area,
            "samples": len(data.time),
            "fit_until_s": fit_until,
            "branches": fit.branches,
            "chosen": fit.chosen,
            **errors,
            **std,
            "assumption": "quasi-linear viscoelastic, neo-Hookean: P = int G(t - s) d(l - l^-2)",
            "fitted": datetime.date.today().isoformat(),
        },
    }
    summary = {
        "path": str(path),
        "test": test,
        **errors,
        "branches": fit.branches,
        "chosen": fit.chosen,
        "held_out": {k: round(v, 6) for k, v in fit.held_out.items()},
        "stretch": round(held, 4),
        "instantaneous_shear_modulus": float(g_inf + np.sum(g)),
        "long_time_shear_modulus": float(g_inf),
        "material": mapping,
        "seconds": round(time.perf_counter() - start, 3),
    }
    response = stress if test == "relaxation" else stretch_measure(stretch)
    return fit, mapping, summary, (data.time, response)


def _yaml_path(out) -> Path:
    """Return ``out`` as a path, or the ValueError of a file that is not YAML."""
    out = Path(out)
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise ValueError(f"--out must name a .yaml file, got {str(out)!r}")
    return out


def write_material(mapping: dict, out) -> None:
    """Write a fitted material mapping as YAML (a header comment says what made it)."""
    out = _yaml_path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    source = mapping["provenance"]["source"]
    header = (
        f"# A fingertip material fitted by `visco-gym fit-material` to {source}: shear moduli\n"
        "# (Pa), relaxation times (s); any environment's `material` (a path or this mapping).\n"
    )
    out.write_text(header + yaml.safe_dump(mapping, sort_keys=False, allow_unicode=True))


def plot_fit(fit: PronyFit, t, response, out, title: str = "", reference=None) -> None:
    """Draw data and fit over log time, the residuals, and the spectrum (a PNG at ``out``).

    ``reference``: a :class:`~visco_gym.model.Material` whose shear relaxation modulus is drawn
    beside the fitted one (a preset to compare with).
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ValueError("--plot needs matplotlib: pip install -e '.[plots]'") from None
    t = np.asarray(t)
    shown = t > 0
    fig, (top, middle, bottom) = plt.subplots(3, 1, figsize=(7, 8.5), constrained_layout=True)
    scale, unit = (1e-3, "kPa") if fit.kind == "relaxation" else (1.0, "")
    label = "nominal stress P" if fit.kind == "relaxation" else "strain measure x"
    top.semilogx(t[shown], response[shown] * scale, ".", ms=1.5, color="0.6", label="data")
    top.semilogx(t[shown], fit.predicted[shown] * scale, "-", color="C3", label="fit")
    top.axvline(fit.hold_start, color="0.8", lw=0.8)
    top.set_ylabel(f"{label} ({unit})" if unit else label)
    top.set_title(title or f"{fit.kind} test: {fit.branches} branches ({fit.chosen})")
    top.legend()
    relative = (fit.predicted - response) * relative_weight(response)
    middle.semilogx(t[shown], 100 * relative[shown], ",", color="C0")
    middle.axhline(0, color="0.5", lw=0.8)
    middle.set_ylim(-5, 5)
    middle.set_ylabel("residual (% of the data)")
    g_inf, g, tau = fit.relaxation()
    grid, spectrum = fit.spectrum
    if fit.kind == "relaxation":
        bottom.semilogx(grid, spectrum * 1e-3, "o", ms=3, color="0.6", label="NNLS on the grid")
    bottom.vlines(tau, 0, np.asarray(g) * 1e-3, color="C3", lw=2, label="fitted branches G_i")
    times = np.geomspace(max(t[shown][0], 1e-6), t[-1], 200)
    twin = bottom.twinx()
    twin.loglog(times, relaxation_modulus(g_inf, g, tau, times) * 1e-3, color="C2", label="G(t)")
    if reference is not None:
        shear = reference.shear(reference.relaxation_modulus(times))
        twin.loglog(times, shear * 1e-3, "--", color="C4", label=f"G(t), {reference.name}")
        twin.legend(loc="center right")
    twin.set_ylabel("G(t) (kPa)", color="C2")
    bottom.set_xlabel("time, relaxation time tau (s)")
    bottom.set_ylabel("branch modulus (kPa)")
    bottom.legend(loc="upper right")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def run(args) -> dict:
    """Run the command from parsed arguments; return the summary (the CLI prints it)."""
    units = parse_units(args.units)
    columns = [c.strip() for c in args.columns.split(",")]
    _yaml_path(args.out)  # a bad --out stops here, before the fit
    fit, mapping, summary, (t, response) = fit_file(
        args.file,
        args.test,
        columns,
        units,
        args.length,
        args.area,
        args.nu,
        args.fit_until,
        args.max_branches,
        args.bootstrap,
        args.seed,
        args.name,
    )
    write_material(mapping, args.out)
    if args.plot:
        plot_fit(fit, t, response, args.plot)
    summary["out"] = str(args.out)
    return summary
