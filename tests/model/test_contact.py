"""Contact stiffness with load ages: MODEL.md §3 numbers and the §5 statements on K."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.strategies import AGES, FORCES, materials
from visco_gym.model import VHB4910, contact_stiffness, effective_radius, hertz_radius
from visco_gym.model.cases import single_finger

NU = 0.48
E_G = 2 * (1 + NU) * 121.4e3  # VHB 4910 glassy Young's modulus, Pa


def test_hertz_radius_model_md():
    # MODEL.md §3: a_0 = 9.295 mm at F_n = 5 N, R_f = 100 mm, flat object, exact definition
    assert hertz_radius(VHB4910, 5.0) == pytest.approx(9.295e-3, rel=5e-4)
    # independent closed form, Eq. 15
    assert hertz_radius(VHB4910, 5.0) == pytest.approx(
        (3 * (1 - NU**2) * 5.0 * 0.1 / (4 * E_G)) ** (1 / 3)
    )


def test_stiffness_at_first_contact_model_md():
    k_n, k_t, k_m = contact_stiffness(VHB4910, 5.0, 0.0, 0.0, 0.0)
    assert k_n == pytest.approx(8680, rel=5e-4)
    assert k_t == pytest.approx(2970, rel=5e-4)
    assert k_m == pytest.approx(0.520, rel=5e-4)


def test_flat_approximation_of_the_paper_is_0p03_percent():
    exact = hertz_radius(VHB4910, 5.0)
    paper_flat = hertz_radius(VHB4910, 5.0, r_b=1000 * 0.1)
    assert paper_flat / exact - 1 == pytest.approx(-1 / 3 * 1e-3, rel=2e-3)


def test_effective_radius_combinations():
    assert effective_radius(0.1, np.inf) == pytest.approx(0.1)
    assert effective_radius(0.1, 0.1) == pytest.approx(0.05)
    assert effective_radius(0.1, -0.2) == pytest.approx(0.2)
    with pytest.raises(ValueError, match=r"r_b=-0\.05"):
        effective_radius(0.1, -0.05)


# MODEL.md §2's g of VHB 4910 at 0, 1 and 10 s (3 significant digits), and E_0 of each definition
# from Table I's shear moduli by hand: E_g = 2 (1 + nu) 121.4 kPa, E_inf = 2 (1 + nu) 13.7 kPa.
G_TABLE = {"exact": (1.0, 0.689, 0.407), "paper": (1.0, 0.859, 0.783)}
E_0 = {"exact": E_G, "paper": 2 * (1 + NU) * 13.7e3}
T_TABLE = np.array([0.0, 1.0, 10.0])


def _first_contact(creep: str) -> tuple[float, float, float, float]:
    """a_0 (Eq. 15, R = R_f = 0.1 m, F = 5 N) and K_n0, K_t0, K_m0 (Eqs. 16-18 at t = 0)."""
    e0 = E_0[creep]
    a0 = (3 * (1 - NU**2) * 5.0 * 0.1 / (4 * e0)) ** (1 / 3)
    s0 = e0 / (2 * (1 + NU))
    return a0, 2 * a0 * e0 / (1 - NU**2), 4 * a0 * s0 / (2 - NU), 16 / 3 * a0**3 * s0


@pytest.mark.parametrize("creep", ["exact", "paper"])
def test_eqs_16_to_18_closed_forms(creep):
    """K(t) under load (t_n = t_t = t_m = t): K_n0 sqrt(g), K_t0 sqrt(g), K_m0 / sqrt(g),
    with g from MODEL.md's table and K_0 by hand (3 significant digits of g: 0.2 %)."""
    g = np.array(G_TABLE[creep])
    _, k_n0, k_t0, k_m0 = _first_contact(creep)
    k_n, k_t, k_m = single_finger(T_TABLE, 5.0, "loaded", creep=creep)
    if creep == "exact":  # MODEL.md's own first-contact numbers
        assert (k_n0, k_t0, k_m0) == pytest.approx((8680, 2970, 0.520), rel=5e-4)
    assert k_n == pytest.approx(k_n0 * np.sqrt(g), rel=2e-3)
    assert k_t == pytest.approx(k_t0 * np.sqrt(g), rel=2e-3)
    assert k_m == pytest.approx(k_m0 / np.sqrt(g), rel=2e-3)


@pytest.mark.parametrize("creep", ["exact", "paper"])
def test_eqs_19_20_closed_forms_with_typo_fixed(creep):
    """Normal load only (t_t = t_m = 0): the contact grows, K_t0 / sqrt(g), K_m0 g^(-3/2)."""
    g = np.array(G_TABLE[creep])
    _, _, k_t0, k_m0 = _first_contact(creep)
    _, k_t, k_m = single_finger(T_TABLE, 5.0, "normal", creep=creep)
    assert k_t == pytest.approx(k_t0 / np.sqrt(g), rel=2e-3)
    # MODEL.md: Eq. 20 should read 8 a0^3 E0 / (3 (1 + nu)) g^(-3/2)
    assert k_m == pytest.approx(k_m0 * g**-1.5, rel=3e-3)


def test_eqs_32_to_34_settled_normal_contact():
    """A normal contact settled for 1e7 s, then loaded: g from MODEL.md's table (exact)."""
    t_long = 1e7
    t = np.array([1.0, 10.0])
    g_inf = 0.113  # MODEL.md §2: g at infinity
    g = np.array([0.689, 0.407])
    a0 = _first_contact("exact")[0]
    k_n, k_t, k_m1 = contact_stiffness(VHB4910, 5.0, t_long, t, t)  # config 1
    _, _, k_m2 = contact_stiffness(VHB4910, 5.0, t_long, t, 0.0)  # config 2
    assert k_n == pytest.approx(2 * a0 * E_G / (1 - NU**2) * np.sqrt(g_inf), rel=3e-3)
    assert k_t == pytest.approx(2 * a0 * E_G / ((1 + NU) * (2 - NU)) * g / np.sqrt(g_inf), rel=3e-3)
    assert k_m1 == pytest.approx(8 * a0**3 * E_G / (3 * (1 + NU)) * g / g_inf**1.5, rel=5e-3)
    assert k_m2 == pytest.approx(8 * a0**3 * E_G / (3 * (1 + NU)) / g_inf**1.5, rel=5e-3)


# --- MODEL.md §5, first statement ---------------------------------------------------------------

T = np.concatenate([[0.0], np.logspace(-2, 3, 60)])


@pytest.mark.parametrize("creep", ["exact", "paper"])
def test_under_load_kn_kt_fall_and_km_rises(creep):
    k_n, k_t, k_m = single_finger(T, 5.0, "loaded", creep=creep)
    assert np.all(np.diff(k_n) < 0) and np.all(np.diff(k_t) < 0)
    assert np.all(np.diff(k_m) > 0)


@pytest.mark.parametrize("creep", ["exact", "paper"])
def test_under_normal_force_only_kt_and_km_rise(creep):
    _, k_t, k_m = single_finger(T, 5.0, "normal", creep=creep)
    assert np.all(np.diff(k_t) > 0) and np.all(np.diff(k_m) > 0)


@pytest.mark.parametrize("loading", ["loaded", "normal"])
def test_all_three_rise_with_normal_force_km_linearly(loading):
    f_n = np.linspace(1.0, 20.0, 40)
    for t in (0.0, 1.0, 30.0):
        k_n, k_t, k_m = single_finger(t, f_n, loading)
        assert np.all(np.diff(k_n) > 0) and np.all(np.diff(k_t) > 0) and np.all(np.diff(k_m) > 0)
        assert np.allclose(k_m / f_n, k_m[0] / f_n[0])  # K_m proportional to F_n
        # K_n, K_t grow with diminishing rate (F_n^(1/3))
        assert np.all(np.diff(k_n, 2) < 0) and np.all(np.diff(k_t, 2) < 0)


def test_concave_object_is_stiffer_than_convex():
    for t in (0.0, 2.0):
        concave = np.array(single_finger(t, 5.0, r_b=-0.3))
        flat = np.array(single_finger(t, 5.0))
        convex = np.array(single_finger(t, 5.0, r_b=0.3))
        assert np.all(concave > flat) and np.all(flat > convex)


def test_gamma_argument_equals_scaled_material():
    t = np.array([0.0, 0.5, 5.0])
    for gamma in (0.5, 3.0):
        direct = contact_stiffness(VHB4910, 4.0, t, t, 0.0, gamma=gamma)
        scaled = contact_stiffness(VHB4910.scaled(gamma), 4.0, t, t, 0.0)
        assert np.allclose(direct, scaled, rtol=1e-12)


@given(materials(), FORCES, AGES, st.floats(0, 1), st.floats(0, 1))
def test_stiffness_positive_and_finite(material, f_n, t_n, frac_t, frac_m):
    ks = contact_stiffness(material, f_n, t_n, frac_t * t_n, frac_m * t_n)
    assert all(np.isfinite(k) and k > 0 for k in ks)


@given(materials(), st.lists(st.tuples(FORCES, AGES, st.floats(0, 1)), min_size=1, max_size=12))
def test_batched_stiffness_equals_loop(material, rows):
    f_n, t_n, frac = (np.array(c) for c in zip(*rows, strict=True))
    batch = np.array(contact_stiffness(material, f_n, t_n, frac * t_n, t_n))
    loop = np.array([contact_stiffness(material, *r[:2], r[2] * r[1], r[1]) for r in rows]).T
    assert np.allclose(batch, loop, rtol=1e-14, atol=0)
