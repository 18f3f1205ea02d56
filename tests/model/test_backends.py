"""The model kernels give the same numbers on Python floats as on numpy arrays."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tests.strategies import AGES, FORCES, materials
from visco_gym.model import grasp
from visco_gym.model.backend import NUMPY, SCALAR
from visco_gym.model.contact import stiffness_from_g


@given(materials(), AGES, st.sampled_from(["exact", "paper"]))
def test_g_kernel_scalar_equals_numpy(material, t, creep):
    assert np.isclose(material.g_kernel(t, creep, SCALAR), material.g(t, creep), rtol=1e-14, atol=0)
    assert isinstance(material.g_kernel(t, creep, SCALAR), float)


@given(materials(), FORCES, AGES, st.floats(0.01, 1.0))
def test_stiffness_kernel_scalar_equals_numpy(material, f_n, t, radius):
    g = material.g_kernel(t, "exact", SCALAR)
    scalar = stiffness_from_g(material, "exact", f_n, radius, g, g, 1.0, SCALAR)
    array = stiffness_from_g(material, "exact", np.array([f_n]), radius, np.array([g]), g, 1.0)
    assert np.allclose(np.array(scalar), np.array(array)[:, 0], rtol=1e-14)


def _contacts(rng, n):
    phi = rng.uniform(0, 2 * np.pi, n)
    return [
        (0.04 * np.cos(p), 0.04 * np.sin(p), -np.cos(p), -np.sin(p), *rng.uniform(0.5, 5.0, 3))
        for p in phi
    ]


@given(st.integers(0, 2**32 - 1), st.integers(2, 4))
def test_planar_kernels_scalar_equal_numpy(seed, n):
    contacts = _contacts(np.random.default_rng(seed), n)
    entries_s = grasp.planar_entries(contacts, SCALAR)
    entries_n = grasp.planar_entries([tuple(np.array([v]) for v in c) for c in contacts], NUMPY)
    assert np.allclose(entries_s, np.array(entries_n)[:, 0], rtol=1e-13)
    metrics_s = grasp.planar_metrics(entries_s, xp=SCALAR)
    assert np.allclose(metrics_s, grasp.grasp_metrics(grasp.planar_matrix(entries_s)), rtol=1e-12)


@given(st.integers(0, 2**32 - 1))
def test_planar_solve_matches_linear_algebra(seed):
    rng = np.random.default_rng(seed)
    entries = grasp.planar_entries(_contacts(rng, 3), SCALAR)
    w = tuple(rng.normal(size=3))
    expected = np.linalg.solve(grasp.planar_matrix(entries), w)
    assert np.allclose(grasp.planar_solve(entries, w, xp=SCALAR), expected, rtol=1e-9)
    assert np.allclose(grasp.planar_solve(entries, w, xp=NUMPY), expected, rtol=1e-9)
