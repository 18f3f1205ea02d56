"""Property-based tests over random valid materials (1-6 branches, 1 ms-1e5 s, 1 kPa-10 MPa)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tests.strategies import AGES, FORCES, materials
from visco_gym.model import contact_stiffness, grasp_metrics, planar_grasp_stiffness

T_GRID = np.concatenate([[0.0], np.logspace(-5, 9, 300)])


@given(materials())
def test_creep_compliance_increases_from_glassy_to_equilibrium(material):
    j = material.creep_compliance(T_GRID)
    assert j[0] == 1.0 / material.e_glassy
    assert np.all(np.diff(j) >= 0)
    assert j[-1] > j[0]
    assert np.all(j <= (1.0 / material.e_inf) * (1 + 1e-9))


@given(materials(), st.sampled_from(["exact", "paper"]))
def test_g_in_unit_interval_non_increasing_from_one(material, creep):
    g = material.g(T_GRID, creep)
    assert g[0] == 1.0
    assert np.all(g > 0) and np.all(g <= 1.0)
    assert np.all(np.diff(g) <= 0)


@given(materials(), st.sampled_from(["exact", "paper"]))
def test_g_tends_to_the_equilibrium_ratio_eq12(material, creep):
    # lambda_1 >= E_inf / (E_g tau_max) (a bound on the slowest root), so by this time every
    # exponential of J is below exp(-50).
    t_end = 50.0 * max(material.tau) * material.e_glassy / material.e_inf
    expected = material.e_inf / material.e_glassy if creep == "exact" else 0.5
    assert np.isclose(material.g(t_end, creep), expected, rtol=1e-9)
    assert material.equilibrium_ratio(creep) == expected


@given(materials())
def test_decay_rates_interlace_the_relaxation_rates(material):
    lam, c = material.creep_spectrum
    rates = np.unique(1.0 / np.array(material.tau))
    lower = np.concatenate([[material.e_inf / material.e_glassy * rates[0]], rates[:-1]])
    assert lam.size <= rates.size
    if lam.size == rates.size:  # no branches merged
        assert np.all(lam >= lower * (1 - 1e-12)) and np.all(lam <= rates)
    assert np.all(c >= 0)
    assert np.isclose(c.sum(), 1 / material.e_inf - 1 / material.e_glassy, rtol=1e-9)


@given(
    materials(),
    st.lists(
        st.tuples(FORCES, AGES, st.floats(0, 1), st.floats(0, 2 * np.pi)), min_size=1, max_size=5
    ),
    st.sampled_from(["exact", "paper"]),
)
def test_grasp_stiffness_from_random_contacts_is_symmetric_psd(material, contacts, creep):
    f_n, t_n, frac, phi = (np.array(c) for c in zip(*contacts, strict=True))
    k_n, k_t, k_m = contact_stiffness(material, f_n, t_n, frac * t_n, frac * t_n, creep=creep)
    positions = 0.05 * np.stack([np.cos(phi), np.sin(phi)], -1)
    normals = -np.stack([np.cos(phi), np.sin(phi)], -1)
    k = planar_grasp_stiffness(positions, normals, k_n, k_t, k_m)
    assert np.array_equal(k, k.T)
    assert np.linalg.eigvalsh(k).min() >= -1e-10 * np.abs(k).max()
    g1, g2, g3 = grasp_metrics(k)
    assert np.isfinite(g1) and g1 >= 0 and np.isfinite(g2) and g2 >= 0 and g3 > 0
