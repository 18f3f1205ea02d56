"""Hypothesis strategies over the model's valid input space, and a check shared by tests."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from visco_gym.model import Material


def log_uniform(lo: float, hi: float):
    """Floats spread evenly over the decades between lo and hi."""
    return st.floats(np.log10(lo), np.log10(hi)).map(lambda x: float(10.0**x))


MODULI = log_uniform(1e3, 1e7)  # Pa
TIMES = log_uniform(1e-3, 1e5)  # s
FORCES = log_uniform(0.1, 100.0)  # N
AGES = st.one_of(st.just(0.0), log_uniform(1e-4, 1e5))  # s


@st.composite
def materials(draw, max_branches: int = 6) -> Material:
    """Random valid generalized Maxwell materials: 1-6 branches, 1 kPa-10 MPa, 1 ms-1e5 s."""
    m = draw(st.integers(1, max_branches))
    return Material(
        e_inf=draw(MODULI),
        e_branches=tuple(draw(MODULI) for _ in range(m)),
        tau=tuple(draw(TIMES) for _ in range(m)),
        nu=draw(st.floats(0.05, 0.495)),
    )


def scaled_material(material: Material, scale: float) -> Material:
    """``material`` with every modulus times ``scale`` (a hidden stiffness scale), by hand."""
    return Material(
        material.e_inf * scale,
        tuple(e * scale for e in material.e_branches),
        material.tau,
        material.nu,
    )


def assert_equal_to_rounding(u, v, rtol: float = 1e-9) -> None:
    """Assert two arrays (or numbers) equal up to rounding: the same infinities, finite values
    within ``rtol`` (and 1e-15 absolute: a structural zero against a rounded one)."""
    u, v = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(v, dtype=float))
    assert np.array_equal(np.isposinf(u), np.isposinf(v))
    assert np.array_equal(np.isneginf(u), np.isneginf(v))
    finite = np.isfinite(u)
    assert np.allclose(u[finite], v[finite], rtol=rtol, atol=1e-15)
