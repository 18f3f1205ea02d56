"""Synthetic relaxation and creep tests in closed form, with a test machine's mess.

The input history is piecewise linear in the strain measure ``x = lambda - lambda^-2``
(relaxation) or in the nominal stress (creep): a ramp of 2 s overshooting the held value by
2.5 %, back to it over 0.5 s (kinks on sample times). Each linear piece's response to an
exponential kernel is integrated by hand here (not with the code under test):
``int_s0^t exp(-(t - s) / tau) r ds = r tau (1 - exp(-(t - s0) / tau))``.
"""

from __future__ import annotations

import numpy as np

RAMP, SETTLE, OVERSHOOT = 2.0, 0.5, 0.025
RATE = 50.0  # Hz


def kinks(held: float) -> list[tuple[float, float]]:
    """``(time, slope change)`` of the input: up over the ramp past ``held``, back to it."""
    peak = held * (1.0 + OVERSHOOT)
    up, down = peak / RAMP, (held - peak) / SETTLE
    return [(0.0, up), (RAMP, down - up), (RAMP + SETTLE, -down)]


def ramp_input(t: np.ndarray, held: float) -> np.ndarray:
    return sum(r * np.clip(t - s, 0.0, None) for s, r in kinks(held))


def stretch_of(x: np.ndarray) -> np.ndarray:
    """Invert ``x = lambda - lambda^-2`` (Newton, to rounding)."""
    lam = 1.0 + x / 3.0
    for _ in range(60):
        lam = lam - (lam - lam**-2 - x) / (1.0 + 2.0 * lam**-3)
    return lam


def relaxation_test(g_inf, g, tau, duration=1800.0, stretch=1.5, noise=1e-3, seed=0):
    """Return ``(t, stretch, stress, true stress)`` of a relaxation test of ``G(t)`` (Pa, s).

    ``noise``: Gaussian, its standard deviation that fraction of the peak stress.
    """
    t = np.arange(0.0, duration + 1e-9, 1.0 / RATE)
    held = stretch - stretch**-2
    x = ramp_input(t, held)
    stress = g_inf * x
    for g_i, tau_i in zip(g, tau, strict=True):
        for s, r in kinks(held):
            stress = stress + g_i * r * tau_i * -np.expm1(-np.clip(t - s, 0.0, None) / tau_i)
    rng = np.random.default_rng(seed)
    noisy = stress + noise * stress.max() * rng.standard_normal(len(t))
    return t, stretch_of(x), noisy, stress


def creep_test(j_0, j, theta, duration=1800.0, stress=20e3, noise=1e-3, seed=0):
    """Return ``(t, stretch, stress, true x)`` of a creep test of ``J(t) = J_0 + sum j (1 - e)``.

    The strain measure's response to each stress ramp piece: ``r (J_0 u + sum j (u - theta
    (1 - exp(-u / theta))))`` with ``u = t - s0``; ``noise`` on ``x`` (of its largest value).
    """
    t = np.arange(0.0, duration + 1e-9, 1.0 / RATE)
    x = np.zeros_like(t)
    for s, r in kinks(stress):
        u = np.clip(t - s, 0.0, None)[:, None]
        x += r * (j_0 * u[:, 0] + np.sum(j * (u + theta * np.expm1(-u / theta)), axis=1))
    rng = np.random.default_rng(seed)
    noisy = x + noise * x.max() * rng.standard_normal(len(t))
    return t, stretch_of(noisy), ramp_input(t, stress), x
