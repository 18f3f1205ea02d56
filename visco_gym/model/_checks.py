"""Input checks shared by the model functions.

Every public function of :mod:`visco_gym.model` validates its inputs with these helpers so that
bad input raises a :class:`ValueError` naming the parameter and the offending value, instead of
propagating a NaN or being clamped silently.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

CREEP_DEFINITIONS = ("exact", "paper")


def _first_bad(values: np.ndarray, bad: np.ndarray) -> str:
    """Describe the first offending element of an array (its value and, for arrays, its index)."""
    if values.ndim == 0:
        return repr(float(values))
    index = tuple(int(i) for i in np.argwhere(bad)[0])
    return f"{float(values[index])!r} at index {index}"


def as_array(name: str, value, *, allow_inf: bool = False) -> np.ndarray:
    """Return ``value`` as a float array; reject NaN (and inf unless ``allow_inf``)."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number or array of them, got {value!r}") from exc
    if raw.dtype.kind not in "biuf":
        hint = ""
        if raw.dtype.kind in "US":
            hint = " (a string: YAML 1.1 reads 1e5 as text, write 1.0e+5)"
        raise ValueError(f"{name} must be a real number or array of them, got {value!r}{hint}")
    arr = raw.astype(float, copy=False)
    bad = np.isnan(arr) if allow_inf else ~np.isfinite(arr)
    if bad.any():
        kind = "must not be NaN" if allow_inf else "must be finite"
        raise ValueError(f"{name} {kind}, got {_first_bad(arr, bad)}")
    return arr


def positive(name: str, value, *, allow_inf: bool = False) -> np.ndarray:
    """Return a finite (or +inf if allowed), strictly positive array."""
    arr = as_array(name, value, allow_inf=allow_inf)
    bad = arr <= 0
    if bad.any():
        raise ValueError(f"{name} must be > 0, got {_first_bad(arr, bad)}")
    return arr


def non_negative(name: str, value) -> np.ndarray:
    """Return a finite array with every element >= 0 (ages, durations)."""
    arr = as_array(name, value)
    bad = arr < 0
    if bad.any():
        raise ValueError(f"{name} must be >= 0, got {_first_bad(arr, bad)}")
    return arr


def poisson_ratio(value) -> float:
    """Poisson's ratio of an isotropic, compressible solid: a scalar in the open range (0, 0.5)."""
    nu = as_array("nu", value)
    if nu.ndim != 0:
        raise ValueError(f"nu must be a scalar, got shape {nu.shape}")
    if not 0.0 < float(nu) < 0.5:
        raise ValueError(f"nu must lie in the open interval (0, 0.5), got {float(nu)!r}")
    return float(nu)


def choice(name: str, value, options: Iterable[str]) -> str:
    """One of a fixed set of names (``creep``, ``loading``...)."""
    options = tuple(options)
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} must be one of {options}, got {value!r}")
    return value


def creep_definition(value) -> str:
    """Return the name of a creep-modulus definition (MODEL.md §2)."""
    return choice("creep", value, CREEP_DEFINITIONS)
