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


def _parallel_jaws(rng, batch=None):
    """Two pads on the sides x = +-w, normals along -+x: the entry k01 is a structural 0."""
    size = () if batch is None else (batch,)
    w, offset = rng.uniform(0.01, 0.05, size), rng.uniform(-0.02, 0.02, size)
    k_n, k_t, k_m = (rng.uniform(0.5, 5.0, size) for _ in range(3))
    if batch is None:
        w, offset, k_n, k_t, k_m = (float(v) for v in (w, offset, k_n, k_t, k_m))
    return [(w, offset, -1.0, 0.0, k_n, k_t, k_m), (-w, offset, 1.0, 0.0, k_n, k_t, k_m)]


def _check_solve_and_metrics(entries, rng, xp) -> None:
    """planar_solve (the weight and a random wrench) and planar_metrics of ``entries`` against
    numpy's solve of the assembled matrix and the eigenvalue metrics (grasp_metrics)."""
    matrix = grasp.planar_matrix(entries)
    wrenches = ((0.0, -2.0, 0.0), tuple(rng.normal(size=3)))
    for w, d in zip(wrenches, grasp.planar_solve(entries, *wrenches, xp=xp), strict=True):
        rhs = np.broadcast_to(w, (*matrix.shape[:-2], 3))[..., None]
        expected = np.linalg.solve(matrix, rhs)[..., 0]
        assert np.allclose(np.moveaxis(np.array(np.broadcast_arrays(*d)), 0, -1), expected)
    metrics = grasp.planar_metrics(entries, xp=xp)
    assert np.allclose(metrics, grasp.grasp_metrics(matrix), rtol=1e-12)


@given(st.integers(0, 2**32 - 1))
def test_parallel_jaws_solve_and_metrics_match_linear_algebra(seed):
    """The shortcuts for a structural k01 = 0 against numpy's solve and the eigenvalue metrics,
    on floats and on a batch."""
    rng = np.random.default_rng(seed)
    for batch in (None, 5):
        entries = grasp.planar_entries(_parallel_jaws(rng, batch), NUMPY)
        assert grasp.is_zero(entries[1])  # the case under test
        _check_solve_and_metrics(entries, rng, SCALAR if batch is None else NUMPY)


@given(st.integers(0, 2**32 - 1))
def test_decoupled_solve_and_metrics_match_linear_algebra(seed):
    """The shortcuts for structural k01 = k02 = 0 (the x force decoupled: a fingertip opposite
    a mirror pair, radial normals) against numpy's solve and the eigenvalue metrics."""
    rng = np.random.default_rng(seed)
    for batch in (None, 5):
        size = () if batch is None else (batch,)
        k00, k11, k22 = (rng.uniform(0.5, 5.0, size) for _ in range(3))
        k12 = rng.uniform(-0.9, 0.9, size) * np.sqrt(k11 * k22)  # positive definite
        entries = (k00, 0.0, 0.0, k11, k12, k22)
        if batch is None:
            entries = tuple(float(v) for v in entries)
        _check_solve_and_metrics(entries, rng, SCALAR if batch is None else NUMPY)


def _check_bounds(a, b, low, high) -> None:
    """The interval's ends satisfy every constraint ``a_i + b_i s >= 0`` (up to rounding), and a
    step beyond a finite end breaks one: the bounds are the tightest, independently of how they
    were found."""
    if low > high:
        return
    for s in (low, high):
        if np.isfinite(s):
            assert np.all(a + b * s >= -1e-9 * (np.abs(a) + np.abs(b * s)) - 1e-300)
    for s, step in ((low, -1.0), (high, 1.0)):
        if np.isfinite(s):
            beyond = s + step * (1e-6 * abs(s) + 1e-9)
            assert np.any(a + b * beyond < 0)


@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from(["arrays", "floats among", "broadcast", "no zero coefficient"]),
)
def test_feasible_interval_of_a_batch_equals_each_environment_alone(seed, layout):
    """Every layout a batch passes (arrays of one shape, floats among them, shapes that
    broadcast), zero coefficients and zero constants included (and a batch without a zero
    coefficient, which skips the test of constraints without P), against each element alone."""
    rng = np.random.default_rng(seed)
    n, m = 40, 9
    # constants mostly positive: about two environments in three have a feasible interval
    a, b = rng.uniform(-0.2, 2.0, size=(m, n)), rng.normal(size=(m, n))
    if layout != "no zero coefficient":
        b[rng.random((m, n)) < 0.15] = 0.0
    a[rng.random((m, n)) < 0.15] = 0.0
    constraints = [(a[i], b[i]) for i in range(m)]
    if layout == "floats among":
        a[0], b[0] = 0.5, -0.25
        constraints[0] = (0.5, -0.25)
    elif layout == "broadcast":  # rows of shape (1, n), one constant of shape (1, 1)
        a[1] = a[1, 0]
        constraints = [(x.reshape(1, n), y.reshape(1, n)) for x, y in constraints]
        constraints[1] = (a[1, :1].reshape(1, 1), b[1].reshape(1, n))
    low, high = NUMPY.feasible_interval(constraints)
    low, high = np.ravel(low), np.ravel(high)
    for j in range(n):  # the single environments' (scalar) interval, and the tightest one
        expected = SCALAR.feasible_interval(list(zip(a[:, j], b[:, j], strict=True)))
        assert (low[j], high[j]) == expected, j
        _check_bounds(a[:, j], b[:, j], low[j], high[j])
    assert (low <= high).any()  # the bounds' check ran


SIGNED = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, -0.0, 1, True])
)


@given(SIGNED, SIGNED)
def test_scalar_minimum_and_maximum_are_the_builtins(x, y):
    """The scalar backend's minimum and maximum return the very object the builtins min and max
    return for two numbers: the first unless the second is strictly smaller (larger), so NaN
    and the signs of zeros come out as with the builtins."""
    assert SCALAR.minimum(x, y) is min(x, y)
    assert SCALAR.maximum(x, y) is max(x, y)
