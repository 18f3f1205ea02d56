"""Generalized Maxwell fingertip materials and their creep response (paper Eqs. 1-12).

A generalized Maxwell solid is an equilibrium spring ``E_inf`` (the paper's parallel spring
``E_0`` of Eq. 4) in parallel with ``m`` Maxwell branches ``(E_i, tau_i = eta_i / E_i)``. Its
relaxation modulus is the Prony series ``E_R(t) = E_inf + sum_i E_i exp(-t / tau_i)`` and its
instantaneous (glassy) modulus ``E_g = E_inf + sum_i E_i``.

Grasping is force controlled, so what matters is creep: the strain under a held unit stress,
the creep compliance ``J(t)``. It has the closed form (MODEL.md §2)::

    J(t) = 1/E_inf - sum_k c_k exp(-lambda_k t),      J(0) = 1/E_g,

with ``lambda_k`` the ``m`` roots of ``E_inf + sum_i E_i s / (s + 1/tau_i) = 0`` at ``s = -lambda``
(one root in each interval between consecutive relaxation rates ``1/tau_i``) and ``c_k`` from the
residues. The paper reaches the same function through a generalized Kelvin chain (Eqs. 6-8 with a
vanishing dashpot ``eta_0``); :meth:`Material.kelvin_chain` implements that literal conversion too.

Units are SI: moduli in Pa, times in s.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np
from scipy.optimize import brentq

from . import _checks
from .backend import NUMPY


class KelvinChain(NamedTuple):
    """A generalized Kelvin model (paper Fig. 1(a), Eq. 1): Kelvin elements in series.

    ``moduli[i]`` is ``E_i^K`` (Pa) and ``times[i]`` is ``tau_i^K = eta_i^K / E_i^K`` (s). An
    element with time 0 is a plain spring (it responds instantaneously).
    """

    moduli: np.ndarray
    times: np.ndarray

    def compliance(self, t) -> np.ndarray:
        """Creep compliance of the chain (Eq. 1 with unit stress), 1/Pa, at times ``t`` (s)."""
        t = _checks.non_negative("t", t)
        out = np.zeros(t.shape)
        for modulus, tau in zip(self.moduli, self.times, strict=True):
            # A zero-time element is a spring: fully extended from t = 0 on.
            response = 1.0 if tau == 0.0 else -np.expm1(-t / tau)
            out = out + response / modulus
        return out


def _branch_arrays(e_branches, tau) -> tuple[np.ndarray, np.ndarray]:
    """Sort branches by relaxation rate; merge branches whose rates agree to rounding.

    Rates within a few ulps of each other are the same branch to machine precision (their
    exponentials agree to the last bits at any time), and merging them keeps every interval
    between consecutive rates wide enough to hold a root of the secular equation.
    """
    rates = 1.0 / np.asarray(tau, dtype=float)
    moduli = np.asarray(e_branches, dtype=float)
    order = np.argsort(rates)
    rates, moduli = rates[order], moduli[order]
    merged_rates, merged_moduli = [], []
    for rate, modulus in zip(rates, moduli, strict=True):
        if merged_rates and rate - merged_rates[-1] <= 8 * np.finfo(float).eps * rate:
            merged_moduli[-1] += modulus
        else:
            merged_rates.append(float(rate))
            merged_moduli.append(float(modulus))
    return np.array(merged_rates), np.array(merged_moduli)


def _secular_roots(
    e_parallel: float, moduli: np.ndarray, rates: np.ndarray, eta0: float = 0.0
) -> np.ndarray:
    """Decay rates of the creep response: roots ``s > 0`` of ``H(-s) = 0``.

    ``H(-s) = e_parallel - eta0 s - sum_i E_i s / (rho_i - s)`` is strictly decreasing between
    consecutive rates ``rho_i`` (it runs from +inf to -inf), so each interval holds exactly one
    root, which Brent's method finds to machine precision. With ``eta0 > 0`` (Eq. 7) a last root
    lies above the largest rate.
    """

    def secular(s: float) -> float:
        return e_parallel - eta0 * s - float(np.sum(moduli * s / (rates - s)))

    def bracketed_root(lo: float, hi: float) -> float:
        # The function has poles at the rates; step one ulp inside the interval.
        a = np.nextafter(lo, np.inf) if lo in rates else lo
        b = np.nextafter(hi, -np.inf) if hi in rates else hi
        fa, fb = secular(a), secular(b)
        if fa <= 0.0:  # root pinned to the lower pole to machine precision
            return float(a)
        if fb >= 0.0:
            return float(b)
        return brentq(secular, a, b, xtol=np.finfo(float).tiny, rtol=4 * np.finfo(float).eps)

    edges = [0.0, *rates.tolist()]
    roots = [bracketed_root(lo, hi) for lo, hi in itertools.pairwise(edges)]
    if eta0 > 0.0:
        # Above the largest rate each branch term is < 2 E_i once s >= 2 rho_max.
        lo = float(rates[-1]) if rates.size else 0.0
        hi = max(2.0 * lo, 2.0 * (e_parallel + 2.0 * float(moduli.sum())) / eta0)
        roots.append(bracketed_root(lo, hi))
    return np.asarray(roots)


@dataclass(frozen=True)
class Material:
    """A generalized Maxwell solid (Eqs. 3-4) defined by Young's moduli.

    Parameters
    ----------
    e_inf : float
        Equilibrium (long-time) Young's modulus, Pa. The paper's parallel spring ``E_0`` of Eq. 4.
    e_branches : sequence of float
        Young's moduli ``E_i`` of the Maxwell branches, Pa.
    tau : sequence of float
        Relaxation times ``tau_i = eta_i / E_i`` of the branches, s.
    nu : float
        Poisson's ratio, in (0, 0.5).
    name : str
        A label used in plots and reports.

    Use :meth:`from_shear` for shear-modulus data (the paper's Table I), :meth:`elastic` for a
    material without viscosity and :meth:`from_dict` for YAML-defined materials.
    """

    e_inf: float
    e_branches: tuple[float, ...] = ()
    tau: tuple[float, ...] = ()
    nu: float = 0.48
    name: str = field(default="custom", compare=False)

    def __post_init__(self) -> None:
        """Validate the moduli and times."""
        e_inf = _checks.positive("e_inf", self.e_inf)
        if e_inf.ndim != 0:
            raise ValueError(f"e_inf must be a scalar, got shape {e_inf.shape}")
        e_branches = np.atleast_1d(_checks.positive("e_branches", self.e_branches))
        tau = np.atleast_1d(_checks.positive("tau", self.tau))
        if e_branches.ndim != 1 or tau.ndim != 1 or e_branches.shape != tau.shape:
            raise ValueError(
                "e_branches and tau must be 1-D sequences of equal length, got "
                f"{len(e_branches)} moduli and {len(tau)} times"
            )
        object.__setattr__(self, "e_inf", float(e_inf))
        object.__setattr__(self, "e_branches", tuple(float(x) for x in e_branches))
        object.__setattr__(self, "tau", tuple(float(x) for x in tau))
        object.__setattr__(self, "nu", _checks.poisson_ratio(self.nu))
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a string, got {self.name!r}")

    # ----------------------------------------------------------------- constructors
    @classmethod
    def from_shear(cls, s_inf, s, tau, nu, name: str = "custom") -> Material:
        """Build from shear moduli (Pa), as tabulated in the paper; ``E = 2 (1 + nu) S``."""
        nu = _checks.poisson_ratio(nu)
        s_inf = _checks.positive("s_inf", s_inf)
        s = np.atleast_1d(_checks.positive("s", s))
        factor = 2.0 * (1.0 + nu)
        return cls(float(factor * s_inf), tuple(factor * s), tuple(np.atleast_1d(tau)), nu, name)

    @classmethod
    def elastic(cls, e, nu=0.48, name: str = "elastic") -> Material:
        """Return an elastic material of Young's modulus ``e`` (Pa): no branches, ``g(t) = 1``."""
        return cls(e, (), (), nu, name)

    @classmethod
    def from_dict(cls, spec: Mapping) -> Material:
        """Build a material from a plain mapping, e.g. one loaded from YAML.

        Accepted forms (all values SI)::

            {preset: "VHB 4910", gamma: 2.0}                      # a preset, optionally scaled
            {name: ..., nu: 0.48, s_inf: ..., s: [...], tau: [...]}   # shear moduli
            {name: ..., nu: 0.48, e_inf: ..., e: [...], tau: [...]}   # Young's moduli
            {name: ..., nu: 0.48, elastic: 3.6e5}                 # elastic, Young's modulus

        ``gamma`` (Eq. 11) may be added to any form, and ``provenance`` (a mapping: where a
        fitted material's data came from and how well it fits, as ``visco-gym fit-material``
        writes it; not used by the model). Unknown keys are an error.
        """
        if not isinstance(spec, Mapping):
            raise ValueError(f"a material spec must be a mapping, got {spec!r}")
        spec = dict(spec)
        gamma = spec.pop("gamma", None)
        provenance = spec.pop("provenance", None)  # where a fitted material came from
        if provenance is not None and not isinstance(provenance, Mapping):
            raise ValueError(f"a material's provenance must be a mapping, got {provenance!r}")
        forms = {
            "preset": {"preset"},
            "shear": {"s_inf", "s", "tau"},
            "young": {"e_inf", "e", "tau"},
            "elastic": {"elastic"},
        }
        optional = {"name", "nu"}
        keys = set(spec)
        matches = [form for form, required in forms.items() if required <= keys]
        if len(matches) != 1:
            raise ValueError(
                "a material spec needs exactly one of: preset; s_inf+s+tau; e_inf+e+tau; "
                f"elastic; got keys {sorted(keys)}"
            )
        form = matches[0]
        unknown = keys - forms[form] - optional
        if unknown:
            raise ValueError(f"unknown material key(s) {sorted(unknown)} for a {form} material")
        name = spec.get("name", "custom")
        if form == "preset":
            if spec["preset"] not in PRESETS:
                raise ValueError(f"preset must be one of {sorted(PRESETS)}, got {spec['preset']!r}")
            material = PRESETS[spec["preset"]]
            if "nu" in spec or "name" in spec:
                raise ValueError("a preset material takes only 'gamma' besides 'preset'")
        elif form == "shear":
            material = cls.from_shear(
                spec["s_inf"], spec["s"], spec["tau"], spec.get("nu", 0.48), name
            )
        elif form == "young":
            material = cls(spec["e_inf"], spec["e"], spec["tau"], spec.get("nu", 0.48), name)
        else:
            material = cls.elastic(
                spec["elastic"], spec.get("nu", 0.48), spec.get("name", "elastic")
            )
        return material if gamma is None else material.scaled(gamma)

    def to_dict(self) -> dict:
        """Return the Young's-modulus form of :meth:`from_dict` (round-trips exactly)."""
        return {
            "name": self.name,
            "nu": self.nu,
            "e_inf": self.e_inf,
            "e": list(self.e_branches),
            "tau": list(self.tau),
        }

    def scaled(self, gamma) -> Material:
        """Scale every relaxation time by the viscosity coefficient ``gamma`` (Eq. 11).

        Larger ``gamma`` means slower creep; the equilibrium state does not depend on it.
        ``m.scaled(gamma).g(t) == m.g(t / gamma)``.
        """
        gamma = _checks.positive("gamma", gamma)
        if gamma.ndim != 0:
            raise ValueError(f"gamma must be a scalar, got shape {gamma.shape}")
        label = self.name if float(gamma) == 1.0 else f"{self.name} (gamma={float(gamma):g})"
        return Material(
            self.e_inf, self.e_branches, tuple(float(gamma) * t for t in self.tau), self.nu, label
        )

    # ----------------------------------------------------------------- moduli
    @property
    def is_elastic(self) -> bool:
        """True for a material without Maxwell branches."""
        return not self.e_branches

    @cached_property
    def e_glassy(self) -> float:
        """Instantaneous (glassy) Young's modulus ``E_g = E_inf + sum E_i``, Pa."""
        return self.e_inf + math.fsum(self.e_branches)

    def shear(self, e) -> np.ndarray:
        """Shear modulus ``S = E / (2 (1 + nu))`` for a Young's modulus ``e`` (Pa)."""
        return np.asarray(e) / (2.0 * (1.0 + self.nu))

    def relaxation_modulus(self, t) -> np.ndarray:
        """Prony series ``E_R(t) = E_inf + sum_i E_i exp(-t / tau_i)``, Pa."""
        t = _checks.non_negative("t", t)
        out = np.full(t.shape, self.e_inf)
        for modulus, tau in zip(self.e_branches, self.tau, strict=True):
            out += modulus * np.exp(-t / tau)
        return out

    def initial_modulus(self, creep: str = "exact") -> float:
        """``E_0 = E(0)`` of a creep definition: ``E_g`` for ``exact``, ``E_inf`` for ``paper``."""
        try:
            return self._initial_moduli[creep]
        except (KeyError, TypeError):
            _checks.creep_definition(creep)  # raises the error naming the bad value
            raise

    @cached_property
    def _initial_moduli(self) -> dict[str, float]:
        return {"exact": self.e_glassy, "paper": self.e_glassy if self.is_elastic else self.e_inf}

    # ----------------------------------------------------------------- creep
    @cached_property
    def creep_spectrum(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lambda_k, c_k)`` of ``J(t) = 1/E_inf - sum c_k exp(-lambda_k t)``; 1/s and 1/Pa."""
        if self.is_elastic:
            return np.empty(0), np.empty(0)
        rates, moduli = _branch_arrays(self.e_branches, self.tau)
        lam = _secular_roots(self.e_inf, moduli, rates)
        # Residue of 1 / (s H(s)) at s = -lambda: c = 1 / (lambda H'(-lambda)).
        h_prime = np.sum(moduli * rates / (rates - lam[:, None]) ** 2, axis=1)
        return lam, 1.0 / (lam * h_prime)

    def creep_compliance(self, t) -> np.ndarray:
        """Creep compliance ``J(t)`` (1/Pa): strain under a unit step stress held since t = 0.

        Exact closed form of the generalized Maxwell solid (MODEL.md §2); increasing from
        ``1/E_g`` at t = 0 to ``1/E_inf``. ``t`` in s, any shape.
        """
        t = _checks.non_negative("t", t)
        return self._compliance(t)

    def _compliance(self, t, xp=NUMPY):
        # J(t) = 1/E_g + sum c_k (1 - exp(-lambda_k t)): exact at t = 0, a sum of non-decreasing
        # terms (so J is monotone to the last bit) and free of cancellation at small t.
        out = (1.0 / self.e_glassy) * xp.ones_like(t) if not self._spectrum_floats else None
        for lam_k, c_k in self._spectrum_floats:
            term = c_k * xp.expm1(-lam_k * t)
            # the first term from the constant itself: the same numbers as 1/E_g * ones - term
            out = (1.0 / self.e_glassy) - term if out is None else out - term
        return out

    @cached_property
    def _spectrum_floats(self) -> tuple[tuple[float, float], ...]:
        return tuple((float(lam), float(c)) for lam, c in zip(*self.creep_spectrum, strict=True))

    def g(self, t, creep: str = "exact") -> np.ndarray:
        """Viscoelastic effect function ``g(t) = E(t) / E_0`` (Eqs. 9-11), dimensionless.

        ``creep="exact"`` (default): ``E(t) = 1/J(t)``, so ``g = J(0)/J(t)``: 1 at t = 0, falling
        to ``E_inf/E_g`` (Eq. 12).
        ``creep="paper"``: Eq. 10 literally, ``g = 1/(1 + E_inf J(t))`` in the limit
        ``eta_0 -> 0``, with ``g(0) = 1`` by definition; it starts at ``1/(1 + E_inf/E_g)`` just
        after t = 0 and tends to 1/2. An elastic material has ``g = 1`` under both.
        """
        creep = _checks.creep_definition(creep)
        t = _checks.non_negative("t", t)
        return self.g_kernel(t, creep)

    def g_kernel(self, t, creep: str, xp=NUMPY):
        """Return :meth:`g` without validation, on either backend (the environments' hot path).

        Parameters
        ----------
        t : float or numpy.ndarray
            Ages (s), already known to be finite and >= 0.
        creep : {"exact", "paper"}
            Creep-modulus definition, already validated.
        xp : backend
            :data:`~visco_gym.model.backend.NUMPY` for arrays, ``SCALAR`` for Python floats.
        """
        if self.is_elastic:
            return xp.ones_like(t)
        compliance = self._compliance(t, xp)
        if creep == "exact":
            return (1.0 / self.e_glassy) / compliance
        return xp.where(t == 0.0, 1.0, 1.0 / (1.0 + self.e_inf * compliance))

    _g = g_kernel  # the name before 0.2

    def creep_modulus(self, t, creep: str = "exact") -> np.ndarray:
        """Creep modulus ``E(t) = E_0 g(t)`` (Eq. 9), Pa; ``E_0`` as :meth:`initial_modulus`."""
        return self.initial_modulus(creep) * self.g(t, creep)

    def equilibrium_ratio(self, creep: str = "exact") -> float:
        """``g(inf)`` (Eq. 12): ``E_inf/E_g`` under ``exact``, 1/2 under ``paper``, 1 if elastic."""
        creep = _checks.creep_definition(creep)
        if self.is_elastic:
            return 1.0
        return self.e_inf / self.e_glassy if creep == "exact" else 0.5

    def kelvin_chain(self, eta0: float | None = None) -> KelvinChain:
        """Return the equivalent generalized Kelvin chain (Eqs. 6-8, after Huang et al.).

        With ``eta0`` given (Pa s): the literal conversion. A dashpot ``eta0`` is put in parallel
        (Eq. 4); the ``m + 1`` roots ``alpha_i`` of Eq. 7 and the ``beta_i`` of Eq. 8 give
        ``E_i^K = eta0 alpha_i / beta_i`` and ``tau_i^K = 1 / alpha_i``. Its compliance converges
        to :meth:`creep_compliance` as ``eta0 -> 0``.

        With ``eta0=None``: the exact limit. ``m`` elements ``(1/c_k, 1/lambda_k)`` and the
        instantaneous spring ``E_g`` (time 0), into which the fastest element degenerates.
        """
        if eta0 is None:
            lam, c = self.creep_spectrum
            return KelvinChain(
                np.concatenate([[self.e_glassy], 1.0 / c]), np.concatenate([[0.0], 1.0 / lam])
            )
        eta0 = _checks.positive("eta0", eta0)
        if eta0.ndim != 0:
            raise ValueError(f"eta0 must be a scalar, got shape {eta0.shape}")
        eta0 = float(eta0)
        rates, moduli = _branch_arrays(self.e_branches, self.tau)
        alpha = _secular_roots(self.e_inf, moduli, rates, eta0=eta0)  # roots of Eq. 7
        # Eq. 8: beta_i = prod_j (E_j/eta_j - alpha_i) / prod_{j != i} (alpha_j - alpha_i)
        diff = alpha[None, :] - alpha[:, None]
        np.fill_diagonal(diff, 1.0)
        beta = np.prod(rates[None, :] - alpha[:, None], axis=1) / np.prod(diff, axis=1)
        return KelvinChain(eta0 * alpha / beta, 1.0 / alpha)  # Eq. 6


VHB4910 = Material.from_shear(
    s_inf=13.7e3,
    s=(56.4e3, 31.5e3, 19.8e3),
    tau=(0.82, 10.7, 500.0),
    nu=0.48,
    name="VHB 4910",
)
"""3M VHB 4910 acrylic elastomer: Hossain, Vu & Steinmann (2012) three-branch set at 50 %
deformation (the paper's ref. [31]; MODEL.md §1 explains why not the paper's Table I)."""

PRESETS: dict[str, Material] = {"VHB 4910": VHB4910}


def instantaneous_elastic(material: Material, creep: str = "exact") -> Material:
    """Return an elastic material with ``material``'s initial modulus ``E(0)`` under ``creep``.

    This is the elastic fingertip of the paper's viscosity-mismatch case (Fig. 10): at t = 0 it
    is indistinguishable from ``material``.
    """
    return Material.elastic(
        material.initial_modulus(creep), material.nu, f"elastic ({material.name})"
    )


def as_materials(materials: Sequence[Material] | None, count: int) -> tuple[Material, ...]:
    """Validate a per-finger material list (default: all VHB 4910)."""
    if materials is None:
        return (VHB4910,) * count
    materials = tuple(materials)
    if len(materials) != count:
        raise ValueError(
            f"materials must list {count} materials (one per finger), got {len(materials)}"
        )
    for i, m in enumerate(materials):
        if not isinstance(m, Material):
            raise ValueError(f"materials[{i}] must be a Material, got {m!r}")
    return materials
