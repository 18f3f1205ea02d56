"""Materials and creep: MODEL.md §1-2, checked against independent numbers and closed forms."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from tests.strategies import materials
from visco_gym.model import VHB4910, Material, instantaneous_elastic

# --- MODEL.md §1: the preset -------------------------------------------------------------------


def test_vhb4910_preset_is_the_hossain_set_in_young_moduli():
    factor = 2 * (1 + 0.48)
    assert VHB4910.nu == 0.48
    assert VHB4910.e_inf == pytest.approx(factor * 13.7e3)
    assert VHB4910.e_branches == pytest.approx(tuple(factor * s for s in (56.4e3, 31.5e3, 19.8e3)))
    assert VHB4910.tau == (0.82, 10.7, 500.0)
    assert VHB4910.e_glassy == pytest.approx(factor * 121.4e3)


# --- MODEL.md §2: g(t) under both definitions --------------------------------------------------


@pytest.mark.parametrize(
    ("t", "expected"), [(0.0, 1.0), (0.2, 0.900), (1.0, 0.689), (10.0, 0.407), (1e7, 0.113)]
)
def test_exact_g_values_of_model_md(t, expected):
    assert VHB4910.g(t) == pytest.approx(expected, abs=5e-4)


@pytest.mark.parametrize(
    ("t", "expected"), [(1e-9, 0.899), (1.0, 0.859), (10.0, 0.783), (1e7, 0.5)]
)
def test_paper_g_values_of_model_md(t, expected):
    assert VHB4910.g(t, creep="paper") == pytest.approx(expected, abs=5e-4)


def test_paper_g_is_one_at_zero_by_definition():
    assert VHB4910.g(0.0, creep="paper") == 1.0


def test_equilibrium_ratio_eq12():
    assert VHB4910.equilibrium_ratio() == pytest.approx(13.7 / 121.4)
    assert VHB4910.equilibrium_ratio("paper") == 0.5


def test_creep_modulus_is_e0_times_g():
    """E(t) = E_0 g(t) against numbers by hand from Table I (nu = 0.48) and MODEL.md's g table:
    exact E_0 = E_g = 2 (1 + nu) 121.4 kPa, paper E_0 = E_inf = 2 (1 + nu) 13.7 kPa."""
    e_g, e_inf = 2 * 1.48 * 121.4e3, 2 * 1.48 * 13.7e3
    t = np.array([0.0, 1.0, 10.0, 1e7])
    exact = np.array([1.0, 0.689, 0.407, 0.113]) * e_g
    paper = np.array([1.0, 0.859, 0.783, 0.5]) * e_inf
    assert VHB4910.creep_modulus(t) == pytest.approx(exact, rel=2e-3)
    assert VHB4910.creep_modulus(t, "paper") == pytest.approx(paper, rel=1e-3)
    assert VHB4910.creep_modulus(1e7) == pytest.approx(e_inf, rel=1e-6)  # E(inf) = E_inf
    # exact definition: E(t) = 1/J(t), J by the independent ODE integration below
    t_ode = np.array([0.0, 0.5, 3.0, 40.0])
    assert VHB4910.creep_modulus(t_ode) == pytest.approx(
        1.0 / _creep_by_ode(VHB4910, t_ode), rel=1e-6
    )


def test_elastic_material_has_no_creep_under_both_definitions():
    elastic = Material.elastic(2.0e5, 0.4)
    t = np.logspace(-3, 4, 20)
    for creep in ("exact", "paper"):
        assert np.all(elastic.g(t, creep) == 1.0)
        assert np.all(elastic.creep_modulus(t, creep) == 2.0e5)
    assert np.allclose(elastic.creep_compliance(t), 1 / 2.0e5)


def test_instantaneous_elastic_matches_initial_modulus():
    for creep in ("exact", "paper"):
        twin = instantaneous_elastic(VHB4910, creep)
        assert twin.is_elastic
        assert twin.creep_modulus(0.0, creep) == pytest.approx(VHB4910.creep_modulus(0.0, creep))


# --- creep compliance against an independent ODE solution --------------------------------------


def _creep_by_ode(material: Material, t_eval: np.ndarray) -> np.ndarray:
    """Strain under unit stress by integrating the generalized Maxwell solid's branch ODEs.

    Branch i has viscous strain v_i with dv_i/dt = (eps - v_i)/tau_i; equilibrium of stresses
    E_inf eps + sum E_i (eps - v_i) = 1 gives eps = (1 + sum E_i v_i) / E_g.
    """
    e = np.array(material.e_branches)
    tau = np.array(material.tau)
    e_g = material.e_glassy

    def strain(v):
        return (1.0 + e @ v) / e_g

    def rhs(_, v):
        return (strain(v) - v) / tau

    sol = solve_ivp(
        rhs,
        (0, t_eval[-1]),
        np.zeros(e.size),
        method="Radau",
        t_eval=t_eval,
        rtol=1e-11,
        atol=1e-16,
    )
    return np.array([strain(v) for v in sol.y.T])


def test_creep_compliance_matches_ode_integration_for_vhb():
    t = np.concatenate([[0.0], np.logspace(-3, 4, 60)])
    assert np.allclose(VHB4910.creep_compliance(t), _creep_by_ode(VHB4910, t), rtol=1e-7)


@given(materials(max_branches=4))
def test_creep_compliance_matches_ode_integration_random(material):
    t = np.concatenate([[0.0], np.logspace(-3, 4, 15)])
    assert np.allclose(material.creep_compliance(t), _creep_by_ode(material, t), rtol=1e-6)


def test_compliance_limits():
    lam, c = VHB4910.creep_spectrum
    assert VHB4910.creep_compliance(0.0) == pytest.approx(1 / VHB4910.e_glassy, rel=1e-12)
    assert VHB4910.creep_compliance(1e9) == pytest.approx(1 / VHB4910.e_inf, rel=1e-12)
    # MODEL.md §2: the m decay rates lie in (0, max 1/tau) and c_k > 0
    assert lam.size == 3 and np.all(lam > 0) and np.all(lam < 1 / min(VHB4910.tau))
    assert np.all(c > 0)


def test_branch_times_equal_to_rounding_are_one_branch():
    # found by hypothesis: relaxation rates one ulp apart left no float between the poles
    close = Material(1e3, (1e3, 1e3), (1.0, 0.9999999999999998), 0.25)
    merged = Material(1e3, (2e3,), (1.0,), 0.25)
    t = np.logspace(-3, 3, 30)
    assert np.allclose(close.creep_compliance(t), merged.creep_compliance(t), rtol=1e-14)


def test_identical_branch_times_merge_exactly():
    split = Material(1e5, (1e5, 2e5, 3e5), (1.0, 1.0, 5.0), 0.3)
    merged = Material(1e5, (3e5, 3e5), (1.0, 5.0), 0.3)
    t = np.logspace(-3, 3, 30)
    assert np.allclose(split.creep_compliance(t), merged.creep_compliance(t), rtol=1e-13)


# --- Eqs. 6-8: the literal Maxwell -> Kelvin conversion ---------------------------------------

T_KELVIN = np.logspace(-3, 4, 400)


def test_kelvin_chain_eq_6_8_converges_to_exact_for_vhb():
    chain = VHB4910.kelvin_chain(eta0=1e-6)
    assert chain.moduli.size == 4  # m + 1 elements
    assert np.all(chain.moduli > 0) and np.all(chain.times > 0)  # alpha_i, beta_i > 0 (ref. [32])
    rel = np.abs(chain.compliance(T_KELVIN) / VHB4910.creep_compliance(T_KELVIN) - 1)
    assert rel.max() < 1e-6
    # MODEL.md: ratio 1 to 1e-7 at eta_0 = 1e-4
    rel4 = np.abs(
        VHB4910.kelvin_chain(1e-4).compliance(T_KELVIN) / VHB4910.creep_compliance(T_KELVIN) - 1
    )
    assert rel4.max() < 1e-7


def test_kelvin_chain_fastest_element_tends_to_glassy_spring():
    for eta0 in (1e-2, 1e-4, 1e-6):
        chain = VHB4910.kelvin_chain(eta0)
        fastest = np.argmin(chain.times)
        assert chain.times[fastest] < 10 * eta0 / VHB4910.e_glassy
        assert chain.moduli[fastest] == pytest.approx(VHB4910.e_glassy, rel=10 * eta0)


def test_kelvin_chain_exact_limit_reproduces_compliance():
    chain = VHB4910.kelvin_chain()
    assert chain.times[0] == 0.0 and chain.moduli[0] == pytest.approx(VHB4910.e_glassy)
    assert np.allclose(chain.compliance(T_KELVIN), VHB4910.creep_compliance(T_KELVIN), rtol=1e-13)


@given(materials())
def test_kelvin_chain_eq_6_8_converges_to_exact_random(material):
    chain = material.kelvin_chain(eta0=1e-6)
    # m + 1 elements, m counting branches with equal times (to rounding) once
    taus = np.sort(material.tau)
    clearly_distinct = 1 + int(np.sum(np.diff(taus) > 1e-12 * taus[1:]))
    assert clearly_distinct + 1 <= chain.moduli.size <= len(set(material.tau)) + 1
    assert np.all(chain.moduli > 0) and np.all(chain.times > 0)
    rel = np.abs(chain.compliance(T_KELVIN) / material.creep_compliance(T_KELVIN) - 1)
    assert rel.max() < 1e-6


def test_paper_g_follows_eq10_with_literal_kelvin_chain():
    # Eq. 10: g = [1 + E_0 sum beta_i/(eta_0 alpha_i) (1 - exp(-alpha_i t))]^-1, E_0 = E_inf
    chain = VHB4910.kelvin_chain(eta0=1e-8)
    t = np.logspace(-2, 3, 30)
    g_eq10 = 1.0 / (1.0 + VHB4910.e_inf * chain.compliance(t))
    assert np.allclose(VHB4910.g(t, "paper"), g_eq10, rtol=1e-7)


# --- Eq. 11: the viscosity coefficient ----------------------------------------------------------


@pytest.mark.parametrize("gamma", [0.25, 1.0, 4.0])
def test_gamma_scales_time(gamma):
    t = np.logspace(-2, 3, 25)
    scaled = VHB4910.scaled(gamma)
    assert scaled.tau == pytest.approx(tuple(gamma * x for x in VHB4910.tau))
    for creep in ("exact", "paper"):
        assert np.allclose(scaled.g(t, creep), VHB4910.g(t / gamma, creep), rtol=1e-12)
        # the end state does not depend on gamma
        assert scaled.equilibrium_ratio(creep) == VHB4910.equilibrium_ratio(creep)


def test_larger_gamma_creeps_slower():
    t = np.array([0.1, 1.0, 10.0])
    assert np.all(VHB4910.scaled(4.0).g(t) > VHB4910.g(t))
    assert np.all(VHB4910.scaled(0.25).g(t) < VHB4910.g(t))


# --- construction, YAML, pickling ---------------------------------------------------------------


def test_from_dict_forms_and_yaml():
    text = """
    name: soft pad
    nu: 0.45
    s_inf: 10.0e+3
    s: [50.0e+3, 20.0e+3]
    tau: [0.5, 20.0]
    gamma: 2.0
    """
    m = Material.from_dict(yaml.safe_load(text))
    ref = Material.from_shear(10e3, (50e3, 20e3), (0.5, 20.0), 0.45).scaled(2.0)
    assert m == ref
    assert Material.from_dict({"preset": "VHB 4910"}) == VHB4910
    assert Material.from_dict({"preset": "VHB 4910", "gamma": 3}) == VHB4910.scaled(3)
    assert Material.from_dict({"elastic": 1e5, "nu": 0.3}) == Material.elastic(1e5, 0.3)
    assert Material.from_dict(VHB4910.to_dict()) == VHB4910


def test_shipped_material_config_loads():
    from pathlib import Path

    path = Path(__file__).parents[2] / "configs" / "materials" / "vhb4910.yaml"
    assert Material.from_dict(yaml.safe_load(path.read_text())) == VHB4910


def test_material_pickles_and_hashes():
    _ = VHB4910.creep_spectrum  # the cached spectrum travels along
    clone = pickle.loads(pickle.dumps(VHB4910))
    assert clone == VHB4910 and hash(clone) == hash(VHB4910)
    assert np.allclose(clone.g([0.3, 3.0]), VHB4910.g([0.3, 3.0]))


@given(materials(), st.lists(st.floats(0, 1e5), min_size=1, max_size=20))
def test_batched_g_equals_loop(material, times):
    t = np.array(times)
    batch = material.g(t.reshape(-1, 1))[:, 0]
    loop = np.array([material.g(x) for x in times])
    assert np.allclose(batch, loop, rtol=1e-14, atol=0)  # SIMD and scalar exp may differ by an ulp
