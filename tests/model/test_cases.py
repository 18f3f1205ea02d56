"""The Section III case studies: every statement of MODEL.md §5 on G1-G3."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.strategies import FORCES
from visco_gym.model import VHB4910, Material, instantaneous_elastic
from visco_gym.model.cases import three_finger, two_finger

CREEPS = ["exact", "paper"]
OFFSETS = np.linspace(0.0, 0.04, 41)
TIMES = np.concatenate([[0.0], np.logspace(-2, 3, 40)])
THETA = np.linspace(0.02, np.pi / 2, 1571)


@pytest.mark.parametrize("creep", CREEPS)
@pytest.mark.parametrize("loading", ["loaded", "normal"])
def test_two_finger_g1_independent_of_offset_g2_rises_g3_falls(creep, loading):
    for t in (0.0, 0.5, 10.0):
        g1, g2, g3 = two_finger(OFFSETS, t, loading=loading, creep=creep)
        assert np.allclose(g1, g1[0], rtol=1e-12)
        assert np.all(np.diff(g2) > 0)
        assert np.all(np.diff(g3) < 0)


@pytest.mark.parametrize("creep", CREEPS)
@pytest.mark.parametrize("loading", ["loaded", "normal"])
def test_two_finger_force_raises_g1_g2_lowers_g3(creep, loading):
    f_n = np.linspace(1.0, 15.0, 30)
    for t in (0.0, 1.0, 20.0):
        g1, g2, g3 = two_finger(0.01, t, f_n, loading=loading, creep=creep)
        assert np.all(np.diff(g1) > 0) and np.all(np.diff(g2) > 0) and np.all(np.diff(g3) < 0)


@pytest.mark.parametrize("creep", CREEPS)
def test_two_finger_normal_force_only_g1_g2_rise_with_time(creep):
    g1, g2, _ = two_finger(0.01, TIMES, loading="normal", creep=creep)
    assert np.all(np.diff(g1) > 0) and np.all(np.diff(g2) > 0)


def test_two_finger_g1_matches_hand_derived_closed_form():
    """det K = 8 K_n K_t (K_t w^2 + K_m) for the parallel grasp, whatever the offset."""
    from visco_gym.model.cases import single_finger

    w = 0.025
    k_n, k_t, k_m = single_finger(TIMES, 7.0, "loaded")
    g1, _, _ = two_finger(0.013, TIMES, 7.0, half_width=w)
    assert np.allclose(g1, np.cbrt(8 * k_n * k_t * (k_t * w**2 + k_m)), rtol=1e-12)


def test_preload_stiffens_the_lifted_grasp():
    """Fig. 13: a longer preload raises G1 and G2 after the lift."""
    preload = np.array([0.0, 0.5, 2.0, 8.0])
    for t in (0.0, 0.5, 3.0):
        g1, g2, _ = two_finger(0.0, t, 13.3, preload=preload)
        assert np.all(np.diff(g1) > 0) and np.all(np.diff(g2) > 0)


def _argmax_theta(metric):
    return THETA[np.argmax(metric, axis=-1)]


@pytest.mark.parametrize("creep", CREEPS)
@pytest.mark.parametrize("loading", ["loaded", "normal"])
def test_three_finger_equal_materials_peak_at_pi_over_3(creep, loading):
    t = np.array([0.0, 0.1, 1.0, 10.0, 100.0])[:, None]
    for metric in three_finger(THETA, t, loading=loading, creep=creep):
        assert np.allclose(_argmax_theta(metric), np.pi / 3, atol=2e-3)


@pytest.mark.parametrize("creep", CREEPS)
def test_three_finger_viscosity_mismatch_moves_the_best_angle(creep):
    mats = [VHB4910, instantaneous_elastic(VHB4910, creep), instantaneous_elastic(VHB4910, creep)]
    # At t = 0 all fingertips agree, so the optimum is the symmetric grasp.
    for metric in three_finger(THETA, 0.0, loading="normal", materials=mats, creep=creep):
        assert _argmax_theta(metric) == pytest.approx(np.pi / 3, abs=2e-3)
    t = np.array([0.0, 0.3, 3.0, 30.0, 300.0])[:, None]
    for loading in ("loaded", "normal"):
        g1, g2, g3 = (
            _argmax_theta(m) - np.pi / 3
            for m in three_finger(THETA, t, loading=loading, materials=mats, creep=creep)
        )
        # G2 and G3 (the weakest direction, the force/moment balance): fingertip 1 softens
        # along x, and the best grasp turns fingertips 2-3 towards -x (a smaller theta), where
        # they take over that stiffness; further as creep proceeds.
        for shift in (g2, g3):
            assert np.all(shift <= 2e-3) and shift[-1] < -0.05
            assert np.all(np.diff(shift) <= 2e-3)
        if loading == "loaded":  # G1, the mean over every direction, barely moves under load
            assert np.all(np.abs(g1) < 0.01)
        else:  # normal load only: fingertip 1's contact grows and every optimum moves down
            assert g1[-1] < -0.05 and np.all(np.diff(g1) <= 2e-3)


def test_mismatch_with_equal_elastic_materials_is_symmetric():
    """Three identical elastic fingertips: no creep, so the optimum stays at pi/3 forever."""
    elastic = Material.elastic(3e5, 0.48)
    for metric in three_finger(THETA, 100.0, materials=[elastic] * 3):
        assert _argmax_theta(metric) == pytest.approx(np.pi / 3, abs=2e-3)


@pytest.mark.parametrize("case,geometry", [(two_finger, 0.012), (three_finger, 1.0)])
def test_loaded_g_at_t0_equals_normal_g_at_t0(case, geometry):
    assert np.allclose(case(geometry, 0.0, loading="loaded"), case(geometry, 0.0, loading="normal"))


@given(
    st.lists(st.tuples(st.floats(-0.05, 0.05), st.floats(0, 100), FORCES), min_size=1, max_size=8),
    st.sampled_from(["loaded", "normal"]),
)
def test_batched_cases_equal_loop(rows, loading):
    x, t, f = (np.array(c) for c in zip(*rows, strict=True))
    theta = 0.3 + np.abs(x) * 20  # in (0, pi/2)
    for case, geometry in ((two_finger, x), (three_finger, theta)):
        batch = np.array(case(geometry, t, f, loading=loading))
        loop = np.array(
            [case(g, ti, fi, loading=loading) for g, ti, fi in zip(geometry, t, f, strict=True)]
        ).T
        assert np.allclose(batch, loop, rtol=1e-12)


def test_cases_broadcast_to_grids():
    g = two_finger(OFFSETS[:, None], TIMES[None, :])
    assert all(x.shape == (OFFSETS.size, TIMES.size) for x in g)
    g = three_finger(
        THETA[:5, None, None], TIMES[None, :3, None], np.array([2.0, 5.0])[None, None, :]
    )
    assert all(x.shape == (5, 3, 2) for x in g)
