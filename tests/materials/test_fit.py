"""Prony fits of synthetic relaxation and creep tests (closed forms: tests.materials.synthetic)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.materials import synthetic
from visco_gym.materials import (
    creep_compliance,
    fit_creep,
    fit_relaxation,
    hereditary,
    relaxation_from_creep,
    relaxation_modulus,
    shear_creep_compliance,
)
from visco_gym.model import Material

# (G_inf, G_i, tau_i) in Pa and s: 1-4 branches, each a decade or more from the next
MATERIALS = {
    "one branch": (20e3, [40e3], [5.0]),
    "two branches": (13.7e3, [56.4e3, 31.5e3], [0.82, 50.0]),
    "VHB 4910 (Hossain)": (13.7e3, [56.4e3, 31.5e3, 19.8e3], [0.82, 10.7, 500.0]),
    "four branches": (10e3, [30e3, 25e3, 20e3, 15e3], [0.6, 6.0, 60.0, 600.0]),
}


def _kelvin(g_inf, g, tau, nu=0.48):
    """The shear creep compliance's Kelvin form of a Maxwell material, by the model's own
    exact interconversion (Material.creep_spectrum): ``(J_0, j_k, theta_k)``."""
    m = Material.from_shear(g_inf, g, tau, nu)
    rates, c = m.creep_spectrum
    factor = 2.0 * (1.0 + nu)  # shear compliance = 2 (1 + nu) x the Young's one
    return factor / m.e_glassy, factor * c, 1.0 / rates


def test_hereditary_is_exact_for_a_ramp_on_regular_and_irregular_samples():
    """The integral of exp(-(t - s) / tau) against a ramp-hold input, closed form by hand;
    regular sampling (lfilter) and jittered sampling (the step-by-step path) alike."""
    tau = np.array([0.3, 4.0, 90.0])
    rng = np.random.default_rng(0)
    for t in (np.arange(0, 60, 0.02), np.sort(rng.uniform(0, 60, 4000))):
        t = np.unique(np.concatenate([[0.0, 2.0], t]))  # the kink on a sample: exact
        x = np.minimum(t, 2.0) * 0.5  # slope 0.5 to 1.0 at 2 s, then held
        # closed form: r tau (1 - e^(-t / tau)) minus the same from the ramp's end
        expected = 0.5 * tau * (-np.expm1(-t[:, None] / tau))
        after = np.clip(t - 2.0, 0, None)[:, None]
        expected -= 0.5 * tau * (-np.expm1(-after / tau))
        assert np.allclose(hereditary(t, x, tau), expected, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("name", sorted(MATERIALS))
def test_a_relaxation_fit_recovers_the_material(name):
    """90,000 samples (1800 s at 50 Hz), a 2 s ramp overshooting 2.5 %, noise of 0.1 % of the
    peak: G(t) within 1 % over the data's span, as many branches as the material has, each
    time within 10 %, and the fit's error over the hold at the noise's level."""
    g_inf, g, tau = MATERIALS[name]
    t, stretch, stress, true = synthetic.relaxation_test(g_inf, g, tau)
    fit = fit_relaxation(t, stretch, stress)
    times = t[1:]
    fitted = relaxation_modulus(*fit.relaxation(), times)
    assert np.max(np.abs(fitted / relaxation_modulus(g_inf, g, tau, times) - 1)) < 0.01
    assert fit.branches == len(tau)
    assert np.allclose(np.sort(fit.times), np.sort(tau), rtol=0.10)
    noise = 1e-3 * true.max() / true[t >= 2.5]  # the noise relative to the stress
    assert fit.rms_relative_error < 1.2 * np.sqrt(np.mean(noise**2))


@pytest.mark.parametrize("name", sorted(MATERIALS))
def test_a_creep_fit_recovers_the_compliance(name):
    """The same materials' creep (a 20 kPa stress ramp with its overshoot, noise of 0.1 % on
    the strain): J(t) within 1 %, the retardation times within 10 %, and converted back to a
    relaxation modulus, G(t) within 1 %."""
    g_inf, g, tau = MATERIALS[name]
    j_0, j, theta = _kelvin(g_inf, g, tau)
    t, stretch, stress, _ = synthetic.creep_test(j_0, j, theta)
    fit = fit_creep(t, stretch, stress)
    times = t[1:]
    fitted = creep_compliance(fit.equilibrium, fit.moduli, fit.times, times)
    assert np.max(np.abs(fitted / creep_compliance(j_0, j, theta, times) - 1)) < 0.01
    assert fit.branches == len(theta)
    assert np.allclose(np.sort(fit.times), np.sort(theta), rtol=0.10)
    relaxation = relaxation_modulus(*fit.relaxation(), times)
    assert np.max(np.abs(relaxation / relaxation_modulus(g_inf, g, tau, times) - 1)) < 0.01


def test_creep_and_relaxation_fits_of_one_material_agree():
    """J(t) of the material fitted to relaxation data (the model's exact J of the fitted G)
    and the direct fit to creep data of the same material: within 1 % over the span."""
    g_inf, g, tau = MATERIALS["VHB 4910 (Hossain)"]
    t, stretch, stress, _ = synthetic.relaxation_test(g_inf, g, tau, seed=3)
    from_relaxation = fit_relaxation(t, stretch, stress).material(nu=0.48)
    t, stretch, stress, _ = synthetic.creep_test(*_kelvin(g_inf, g, tau), seed=4)
    creep = fit_creep(t, stretch, stress)
    times = t[1:]
    direct = creep_compliance(creep.equilibrium, creep.moduli, creep.times, times)
    assert np.max(np.abs(shear_creep_compliance(from_relaxation, times) / direct - 1)) < 0.01


def test_relaxation_from_creep_inverts_the_models_interconversion():
    """Maxwell -> Kelvin by Material.creep_spectrum (secular roots), Kelvin -> Maxwell by
    relaxation_from_creep: the same moduli and times to 1e-9; G(0) J(0) = 1 and
    G_inf J_inf = 1 exactly as the limits say."""
    g_inf, g, tau = MATERIALS["four branches"]
    j_0, j, theta = _kelvin(g_inf, g, tau)
    back_inf, back_g, back_tau = relaxation_from_creep(j_0, j, theta)
    order = np.argsort(back_tau)
    assert back_inf == pytest.approx(g_inf, rel=1e-9)
    assert np.allclose(back_g[order], g, rtol=1e-9) and np.allclose(back_tau[order], tau, rtol=1e-9)
    assert (back_inf + back_g.sum()) * j_0 == pytest.approx(1.0, rel=1e-12)
    assert back_inf * (j_0 + j.sum()) == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(ValueError, match="J_0 > 0"):
        relaxation_from_creep(0.0, j, theta)


def test_a_fit_until_predicts_the_rest_of_the_hold():
    """Fitted on t < 600 s of a material whose longest time is 500 s, the stress of the
    600-1800 s hold is predicted within 1 % RMS (the reported error after the window)."""
    g_inf, g, tau = MATERIALS["VHB 4910 (Hossain)"]
    t, stretch, stress, true = synthetic.relaxation_test(g_inf, g, tau, seed=5)
    fit = fit_relaxation(t, stretch, stress, fit_until=600.0)
    later = t > 600.0
    predicted = fit.predicted[later]
    own = np.sqrt(np.mean((predicted / true[later] - 1) ** 2))
    assert own < 0.01 and fit.rms_relative_error_after_fit_window < 0.02


def test_the_bootstrap_error_matches_the_spread_over_noise_draws():
    """The block bootstrap's standard error of each time against the spread of the times
    fitted to ten independent noise draws (the same material): within a factor of 3."""
    g_inf, g, tau = MATERIALS["two branches"]
    draws = []
    for seed in range(10):
        t, stretch, stress, _ = synthetic.relaxation_test(g_inf, g, tau, noise=3e-3, seed=seed)
        draws.append(np.sort(fit_relaxation(t, stretch, stress).times))
    spread = np.std(draws, axis=0, ddof=1)
    t, stretch, stress, _ = synthetic.relaxation_test(g_inf, g, tau, noise=3e-3, seed=99)
    fit = fit_relaxation(t, stretch, stress, bootstrap=30, seed=1)
    order = np.argsort(fit.times)
    ratio = fit.times_std[order] / spread
    assert np.all((ratio > 1 / 3) & (ratio < 3)), (fit.times_std, spread)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"t": "reversed"}, r"t must increase, but t\[1\]"),
        ({"stress": "nan"}, r"stress\[5\] is nan"),
        ({"stretch": "short"}, "one length"),
        ({"stretch": "zero"}, r"stretch\[0\] is 0.0"),
        ({"fit_until": 1e6}, "fit_until must lie within the data"),
        ({"fit_until": 3.0}, "fit_until must leave some of the hold"),
        ({"max_branches": 0}, "max_branches must be an integer"),
        ({"bootstrap": -1}, "bootstrap must be an integer"),
    ],
)
def test_bad_input_is_a_value_error_naming_it(change, message):
    t, stretch, stress, _ = synthetic.relaxation_test(20e3, [40e3], [5.0], duration=60.0)
    kwargs = {}
    for key, how in change.items():
        if key == "t":
            t = t[::-1].copy()
        elif key == "stress":
            stress = stress.copy()
            stress[5] = np.nan
        elif how == "short":
            stretch = stretch[:-1]
        elif how == "zero":
            stretch = stretch.copy()
            stretch[0] = 0.0
        else:
            kwargs[key] = how
    with pytest.raises(ValueError, match=message):
        fit_relaxation(t, stretch, stress, **kwargs)
