"""Counter-based random numbers for episode sampling.

Every random quantity of an episode is a pure function of ``(seed, episode index, slot)``:
``u = splitmix64(splitmix64(splitmix64(seed) + episode) + slot)`` mapped to [0, 1). A single
environment evaluates it on Python ints; the native vector environment evaluates it for all its
sub-environments at once on numpy ``uint64`` arrays. Both give bitwise the same numbers, so
``make_vec(id, num_envs=N)`` seeded with ``s`` reproduces N single environments seeded with
``s, s + 1, ..., s + N - 1`` (Gymnasium's convention) while sampling 1024 episodes in a few
numpy calls.
"""

from __future__ import annotations

import math

import numpy as np

_MASK = (1 << 64) - 1
_GOLDEN = 0x9E3779B97F4A7C15
_M1 = 0xBF58476D1CE4E5B9
_M2 = 0x94D049BB133111EB
_TO_UNIT = 2.0**-53


def _splitmix64_int(x: int) -> int:
    x = (x + _GOLDEN) & _MASK
    x = ((x ^ (x >> 30)) * _M1) & _MASK
    x = ((x ^ (x >> 27)) * _M2) & _MASK
    return x ^ (x >> 31)


def _splitmix64_array(x: np.ndarray) -> np.ndarray:
    # uint64 array arithmetic wraps modulo 2**64, as the algorithm intends.
    x = x + np.uint64(_GOLDEN)
    x = (x ^ (x >> np.uint64(30))) * np.uint64(_M1)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(_M2)
    return x ^ (x >> np.uint64(31))


def uniforms_scalar(seed: int, episode: int, count: int) -> list[float]:
    """``count`` uniforms in [0, 1) for one episode of one environment."""
    base = _splitmix64_int((_splitmix64_int(seed & _MASK) + episode) & _MASK)
    out = []
    for slot in range(count):  # _splitmix64_int inlined: this runs at every reset
        x = (base + slot + _GOLDEN) & _MASK
        x = ((x ^ (x >> 30)) * _M1) & _MASK
        x = ((x ^ (x >> 27)) * _M2) & _MASK
        out.append(((x ^ (x >> 31)) >> 11) * _TO_UNIT)
    return out


def uniforms_array(seeds: np.ndarray, episodes: np.ndarray, count: int) -> np.ndarray:
    """``(N, count)`` uniforms for N environments; row i is ``uniforms_scalar(seeds[i], ...)``."""
    seeds = np.asarray(seeds, dtype=np.uint64)
    episodes = np.asarray(episodes, dtype=np.uint64)
    base = _splitmix64_array(_splitmix64_array(seeds) + episodes)
    slots = np.arange(count, dtype=np.uint64)
    bits = _splitmix64_array(base[:, None] + slots[None, :])
    return (bits >> np.uint64(11)).astype(np.float64) * _TO_UNIT


def seed_from_generator(rng: np.random.Generator) -> int:
    """Return a 63-bit seed drawn from a Gymnasium ``np_random`` generator (for unseeded resets)."""
    return int(rng.integers(0, 2**63 - 1))


def normals_scalar(key: int, start: int, count: int) -> list[float]:
    """``count`` standard normal deviates of the stream ``key``, counters ``start, start + 1, ...``.

    Box-Muller on counter-based uniforms: deviate ``start + i`` uses the uniforms of counters
    ``2 (start + i)`` and ``2 (start + i) + 1``. :func:`normals_array` gives the same numbers.
    """
    out = []
    for i in range(start, start + count):
        u1 = 1.0 - (_splitmix64_int((key + 2 * i) & _MASK) >> 11) * _TO_UNIT  # in (0, 1]
        u2 = (_splitmix64_int((key + 2 * i + 1) & _MASK) >> 11) * _TO_UNIT
        out.append(math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2))
    return out


def normals_array(keys: np.ndarray, start, count: int) -> np.ndarray:
    """``(N, count)`` normal deviates; row i is ``normals_scalar(keys[i], start[i], count)``."""
    keys = np.asarray(keys, dtype=np.uint64)
    counters = np.asarray(start, dtype=np.uint64)[..., None] + np.arange(count, dtype=np.uint64)
    base = keys[..., None] + np.uint64(2) * counters
    u1 = 1.0 - (_splitmix64_array(base) >> np.uint64(11)).astype(np.float64) * _TO_UNIT
    u2 = (_splitmix64_array(base + np.uint64(1)) >> np.uint64(11)).astype(np.float64) * _TO_UNIT
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


def stream_key(u: float | np.ndarray):
    """Return a noise-stream key (an integer below 2**53, exact as a float) from a uniform draw."""
    return (
        np.floor(np.asarray(u) * 2.0**53) if isinstance(u, np.ndarray) else math.floor(u * 2.0**53)
    )
