"""Grasp stiffness matrices and metrics: closed forms, PSD, invariances, batching."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from visco_gym.model import grasp_metrics, planar_grasp_stiffness, spatial_grasp_stiffness
from visco_gym.model.cases import two_finger_contacts


def _rot2(phi):
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


def _random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _reference_metrics(k, n_force):
    """G1-G3 straight from the definitions (Eqs. 27-29) with a full SVD."""
    s = np.linalg.svd(k, compute_uv=False)
    s_f = np.linalg.svd(k[:n_force, :n_force], compute_uv=False)
    s_m = np.linalg.svd(k[n_force:, n_force:], compute_uv=False)
    gmean = lambda x: np.prod(x) ** (1 / len(x))  # noqa: E731
    return gmean(s), np.sqrt(s_f.min() * s_m.min()), gmean(s_f) / gmean(s_m)


def test_two_finger_matrix_closed_form():
    """K of two parallel fingers at (+-w, X), derived by hand from Eq. 21."""
    w, x, kn, kt, km = 0.03, 0.012, 8000.0, 2500.0, 0.6
    pos, nrm = two_finger_contacts(x, w)
    k = planar_grasp_stiffness(pos, nrm, [kn, kn], [kt, kt], [km, km])
    expected = np.array(
        [
            [2 * kn, 0.0, 2 * kn * x],
            [0.0, 2 * kt, 0.0],
            [2 * kn * x, 0.0, 2 * kn * x**2 + 2 * kt * w**2 + 2 * km],
        ]
    )
    assert np.allclose(k, expected, rtol=1e-13, atol=1e-12)
    g1, g2, g3 = grasp_metrics(k)
    assert g1 == pytest.approx((8 * kn * kt * (kt * w**2 + km)) ** (1 / 3), rel=1e-12)
    assert g2 == pytest.approx(np.sqrt(2 * min(kn, kt) * expected[2, 2]), rel=1e-12)
    assert g3 == pytest.approx(np.sqrt(4 * kn * kt) / expected[2, 2], rel=1e-12)


def _well_conditioned(rng, dim: int) -> np.ndarray:
    """A random SPD matrix with singular values in [s, 100 s], s log-uniform over 1e-2..1e4."""
    q, r = np.linalg.qr(rng.normal(size=(dim, dim)))
    q = q * np.sign(np.diag(r))
    scale = 10.0 ** rng.uniform(-2, 4)
    return (q * (scale * 10.0 ** rng.uniform(0, 2, size=dim))) @ q.T


@given(st.integers(0, 2**32 - 1), st.sampled_from([3, 6]))
def test_metrics_match_svd_definitions(seed, dim):
    """Condition numbers <= 100 (K and, as principal blocks of an SPD matrix, K_FF and K_MM):
    each metric agrees with its SVD definition to 1e-11 of itself, whatever the scale."""
    rng = np.random.default_rng(seed)
    k = _well_conditioned(rng, dim)
    assert np.linalg.cond(k) <= 100.0 + 1e-6
    got = grasp_metrics(k)
    ref = _reference_metrics(k, 2 if dim == 3 else 3)
    for name, g, g_ref in zip(("G1", "G2", "G3"), got, ref, strict=True):
        assert g == pytest.approx(g_ref, rel=1e-11, abs=0), name


def _random_planar_grasp(rng, n):
    phi = rng.uniform(0, 2 * np.pi, n)
    r = rng.uniform(0.01, 0.1, n)
    normal_angle = phi + np.pi + rng.uniform(-0.5, 0.5, n)
    positions = np.stack([r * np.cos(phi), r * np.sin(phi)], -1)
    normals = np.stack([np.cos(normal_angle), np.sin(normal_angle)], -1)
    ks = [rng.uniform(1e3, 1e4, n), rng.uniform(1e3, 1e4, n), rng.uniform(0.01, 1.0, n)]
    return positions, normals, ks


def _random_spatial_grasp(rng, n):
    positions = rng.normal(size=(n, 3)) * 0.05
    normals = -positions / np.linalg.norm(positions, axis=-1, keepdims=True)
    normals = normals + 0.2 * rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    ks = [rng.uniform(1e3, 1e4, n), rng.uniform(1e3, 1e4, n), rng.uniform(0.01, 1.0, n)]
    return positions, normals, ks


@given(st.integers(0, 2**32 - 1), st.integers(1, 6))
def test_planar_grasp_is_symmetric_psd(seed, n):
    pos, nrm, ks = _random_planar_grasp(np.random.default_rng(seed), n)
    k = planar_grasp_stiffness(pos, nrm, *ks)
    assert np.allclose(k, k.T, rtol=0, atol=1e-12 * np.abs(k).max())
    assert np.linalg.eigvalsh(k).min() >= -1e-10 * np.abs(k).max()


@given(st.integers(0, 2**32 - 1), st.integers(1, 6))
def test_spatial_grasp_is_symmetric_psd(seed, n):
    pos, nrm, ks = _random_spatial_grasp(np.random.default_rng(seed), n)
    k = spatial_grasp_stiffness(pos, nrm, *ks)
    assert np.allclose(k, k.T, rtol=0, atol=1e-12 * np.abs(k).max())
    assert np.linalg.eigvalsh(k).min() >= -1e-10 * np.abs(k).max()


@given(st.integers(0, 2**32 - 1), st.integers(2, 6), st.floats(0, 2 * np.pi))
def test_planar_metrics_invariant_to_rotation_and_contact_order(seed, n, phi):
    rng = np.random.default_rng(seed)
    pos, nrm, ks = _random_planar_grasp(rng, n)
    base = grasp_metrics(planar_grasp_stiffness(pos, nrm, *ks))
    rot = _rot2(phi)
    rotated = grasp_metrics(planar_grasp_stiffness(pos @ rot.T, nrm @ rot.T, *ks))
    order = rng.permutation(n)
    permuted = grasp_metrics(
        planar_grasp_stiffness(pos[order], nrm[order], *(k[order] for k in ks))
    )
    assert np.allclose(rotated, base, rtol=1e-9)
    assert np.allclose(permuted, base, rtol=1e-12)


@given(st.integers(0, 2**32 - 1), st.integers(2, 6))
def test_spatial_metrics_invariant_to_rotation_and_contact_order(seed, n):
    rng = np.random.default_rng(seed)
    pos, nrm, ks = _random_spatial_grasp(rng, n)
    base = grasp_metrics(spatial_grasp_stiffness(pos, nrm, *ks))
    rot = _random_rotation(rng)
    rotated = grasp_metrics(spatial_grasp_stiffness(pos @ rot.T, nrm @ rot.T, *ks))
    order = rng.permutation(n)
    permuted = grasp_metrics(
        spatial_grasp_stiffness(pos[order], nrm[order], *(k[order] for k in ks))
    )
    assert np.allclose(rotated, base, rtol=1e-8)
    assert np.allclose(permuted, base, rtol=1e-10)


def test_spatial_force_block_contains_planar_one():
    """For contacts in the x-z plane both models share the (x, z) force block."""
    rng = np.random.default_rng(3)
    pos, nrm, ks = _random_planar_grasp(rng, 3)
    planar = planar_grasp_stiffness(pos, nrm, *ks)
    lift = lambda v: np.stack([v[:, 0], np.zeros(len(v)), v[:, 1]], -1)  # noqa: E731
    spatial = spatial_grasp_stiffness(lift(pos), lift(nrm), *ks)
    xz = [0, 2]
    assert np.allclose(spatial[np.ix_(xz, xz)], planar[:2, :2], rtol=1e-12)
    # out of plane: tangential stiffness of every contact
    assert spatial[1, 1] == pytest.approx(ks[1].sum())


def test_spatial_torsion_about_normal_is_km():
    """A single contact at the origin with normal z resists twist about z by K_m alone."""
    k = spatial_grasp_stiffness([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], [5.0e3], [2.0e3], [0.7])
    assert np.allclose(np.diag(k), [2e3, 2e3, 5e3, 0, 0, 0.7])


@given(hnp.arrays(float, (5, 2, 3, 3), elements=st.floats(-1, 1)))
def test_batched_metrics_equal_loop(raw):
    k = raw @ np.swapaxes(raw, -1, -2) + np.eye(3) * 1e-3
    batch = np.array(grasp_metrics(k))
    loop = np.array([[grasp_metrics(k[i, j]) for j in range(2)] for i in range(5)])
    assert np.allclose(np.moveaxis(batch, 0, -1), loop, rtol=1e-13)


def test_singular_moment_block_gives_infinite_g3():
    k = np.diag([1.0, 2.0, 0.0])
    g1, g2, g3 = grasp_metrics(k)
    assert g1 == 0 and g2 == 0 and g3 == np.inf


@pytest.mark.parametrize("k", [np.diag([1.0, -2.0, 3.0]), np.diag([1.0, 2, 3, 4, 5, -6.0])])
def test_indefinite_matrix_is_rejected(k):
    with pytest.raises(ValueError, match="positive semi-definite"):
        grasp_metrics(k)


@given(st.integers(0, 2**32 - 1), st.integers(1, 5))
def test_planar_stiffness_equals_eq21_jacobian_form(seed, n):
    """The per-entry hot path equals sum_j J_j^T diag(K_n, K_t, K_m) J_j built from Eq. 21."""
    from visco_gym.model import planar_contact_jacobian

    pos, nrm, ks = _random_planar_grasp(np.random.default_rng(seed), n)
    jac = planar_contact_jacobian(pos, nrm)
    expected = sum(jac[c].T @ np.diag([k[c] for k in ks]) @ jac[c] for c in range(n))
    assert np.allclose(planar_grasp_stiffness(pos, nrm, *ks), expected, rtol=1e-12, atol=1e-12)
