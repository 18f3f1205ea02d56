"""The counter-based random numbers: SplitMix64's reference outputs, the batch paths against the
per-episode ones, and the normal deviates' distribution."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from visco_gym.tasks.rng import (
    _splitmix64_array,
    _splitmix64_int,
    normals_columns,
    normals_scalar,
    seed_bases,
    uniforms_columns,
    uniforms_scalar,
)

# SplitMix64 (Steele, Lea and Flood 2014; Vigna's splitmix64.c) from state 0: its first three
# outputs, the published reference values
SPLITMIX64_FROM_ZERO = (0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F)
GOLDEN = 0x9E3779B97F4A7C15


def test_splitmix64_gives_the_reference_outputs_on_ints_and_arrays():
    states = [(k * GOLDEN) % 2**64 for k in range(3)]  # the generator's state before each output
    assert tuple(_splitmix64_int(s) for s in states) == SPLITMIX64_FROM_ZERO
    array = _splitmix64_array(np.array(states, dtype=np.uint64))
    assert tuple(int(x) for x in array) == SPLITMIX64_FROM_ZERO


def test_uniforms_are_the_hashed_counters_top_53_bits_and_batches_agree():
    """``u = splitmix64(splitmix64(splitmix64(seed) + episode) + slot) >> 11, times 2^-53``,
    for one episode (Python ints) and for a batch (numpy columns), bitwise alike."""
    seed, episode, count = 12345, 7, 11
    base = _splitmix64_int((_splitmix64_int(seed) + episode) % 2**64)
    by_hand = [(_splitmix64_int((base + slot) % 2**64) >> 11) * 2.0**-53 for slot in range(count)]
    assert uniforms_scalar(seed, episode, count) == by_hand
    seeds = np.array([0, 1, seed, 2**63 + 5, 2**64 - 1], dtype=np.uint64)
    episodes = np.array([0, 3, episode, 1, 2**40], dtype=np.uint64)
    columns = uniforms_columns(seeds, episodes, count)
    hashed = uniforms_columns(seeds, episodes, count, bases=seed_bases(seeds))
    assert np.array_equal(columns, hashed)
    for i, (s, e) in enumerate(zip(seeds, episodes, strict=True)):
        assert columns[:, i].tolist() == uniforms_scalar(int(s), int(e), count)
    assert ((columns >= 0.0) & (columns < 1.0)).all()


def test_normal_deviates_of_a_batch_equal_one_episodes_within_an_ulp():
    keys = np.array([0, 17, 2**52 + 3, 9_007_199_254_740_991], dtype=np.uint64)
    starts = np.array([0, 8, 16, 400], dtype=np.uint64)
    columns = normals_columns(keys, starts, 8)
    for i, (key, start) in enumerate(zip(keys, starts, strict=True)):
        scalar = np.array(normals_scalar(int(key), int(start), 8))
        # numpy's vectorized log and cos may differ from the C library's in the last bit
        assert np.all(np.abs(columns[:, i] - scalar) <= 4 * np.spacing(np.abs(scalar)))


def test_a_streams_deviates_do_not_depend_on_where_a_reading_starts():
    """Reading ``k`` of ``m`` deviates is the slice ``[k m, (k + 1) m)`` of one stream."""
    key, m = 987_654_321, 8
    stream = normals_scalar(key, 0, 5 * m)
    for k in range(5):
        assert normals_scalar(key, k * m, m) == stream[k * m : (k + 1) * m]


@pytest.mark.parametrize(("start", "count"), [(1, 8), (0, 7)])
def test_odd_start_or_count_is_an_error_naming_them(start, count):
    with pytest.raises(ValueError, match=f"got {start} and {count}"):
        normals_scalar(1, start, count)


def test_normal_deviates_are_standard_normal_and_the_pairs_uncorrelated():
    """200,000 deviates (1,000 streams x 200): mean 0 and variance 1 within 4 standard errors,
    the two deviates of a Box-Muller pair uncorrelated, the tail shares of N(0, 1), and a
    Kolmogorov-Smirnov test against N(0, 1) that does not reject."""
    keys = (np.arange(1000, dtype=np.uint64) * np.uint64(2654435761)) + np.uint64(11)
    z = normals_columns(keys, np.zeros(1000, dtype=np.uint64), 200)  # (200, 1000)
    flat = z.ravel()
    n = flat.size
    assert abs(flat.mean()) < 4.0 / math.sqrt(n)
    assert abs(flat.var() - 1.0) < 4.0 * math.sqrt(2.0 / n)
    pair_correlation = np.corrcoef(z[0::2].ravel(), z[1::2].ravel())[0, 1]
    assert abs(pair_correlation) < 4.0 / math.sqrt(n / 2)
    for threshold in (1.0, 1.96, 3.0):
        share = np.mean(np.abs(flat) > threshold)
        expected = 2.0 * stats.norm.sf(threshold)
        assert abs(share - expected) < 4.0 * math.sqrt(expected * (1 - expected) / n)
    assert stats.kstest(flat, "norm").pvalue > 1e-3
