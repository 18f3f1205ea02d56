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
_TWO_PI = 2.0 * math.pi
_TO_UNIT_32 = 2.0**-32
_LOW_32 = (1 << 32) - 1
_GOLDEN_U64, _M1_U64, _M2_U64 = np.uint64(_GOLDEN), np.uint64(_M1), np.uint64(_M2)
_S11, _S27, _S30, _S31, _S32 = (np.uint64(k) for k in (11, 27, 30, 31, 32))


def _splitmix64_int(x: int) -> int:
    x = (x + _GOLDEN) & _MASK
    x = ((x ^ (x >> 30)) * _M1) & _MASK
    x = ((x ^ (x >> 27)) * _M2) & _MASK
    return x ^ (x >> 31)


def _splitmix64_array(x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    # uint64 array arithmetic wraps modulo 2**64, as the algorithm intends. In place (into
    # ``out``, ``x`` itself allowed) with one scratch array: the batch paths run every step.
    x = np.add(x, _GOLDEN_U64, out=out)
    scratch = np.right_shift(x, _S30)
    x ^= scratch
    x *= _M1_U64
    np.right_shift(x, _S27, out=scratch)
    x ^= scratch
    x *= _M2_U64
    np.right_shift(x, _S31, out=scratch)
    x ^= scratch
    return x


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
    return uniforms_columns(seeds, episodes, count).T


def seed_bases(seeds: np.ndarray) -> np.ndarray:
    """Return the hashed seeds ``splitmix64(seed)`` every episode of a seed draws from."""
    return _splitmix64_array(np.asarray(seeds, dtype=np.uint64))


def uniforms_columns(
    seeds: np.ndarray, episodes: np.ndarray, count: int, bases: np.ndarray | None = None
) -> np.ndarray:
    """``(count, N)`` uniforms: column i is ``uniforms_scalar(seeds[i], episodes[i], count)``.

    The layout a batch of episodes samples from (a contiguous row per slot). ``bases``: the
    seeds' :func:`seed_bases`, if kept (an environment's restarts hash its seed once).
    """
    episodes = np.asarray(episodes, dtype=np.uint64)
    base = (seed_bases(seeds) if bases is None else bases) + episodes
    _splitmix64_array(base, out=base)
    bits = np.arange(count, dtype=np.uint64)[:, None] + base
    _splitmix64_array(bits, out=bits)
    bits >>= _S11
    out = bits.astype(np.float64)
    out *= _TO_UNIT
    return out


SEED_LIMIT = 1 << 64  # a seed is the key of 64-bit counters: seeds lie in [0, 2**64)


def check_seed(seed, count: int = 1, name: str = "seed") -> int:
    """Return ``seed`` as an int if ``seed, ..., seed + count - 1`` are all admissible seeds.

    A seed keys the counter-based streams of its episodes: an integer in ``[0, 2**64)``. A
    larger one would wrap onto a smaller one's tasks (the counters run modulo 2**64) and a
    negative one has no stream, so anything else is a ``ValueError`` naming ``name`` and the
    value. ``count``: the seeds a batch takes from it (a vector environment's ``num_envs``, an
    evaluation's tasks), which must all lie below 2**64.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"{name} must be an integer in [0, 2**64), got {seed!r}")
    value = int(seed)
    if count > 1 and not 0 <= value <= SEED_LIMIT - count:
        raise ValueError(
            f"{name} must be an integer in [0, 2**64 - {count}] (the {count} seeds {name}, "
            f"{name} + 1, ... lie below 2**64), got {value}"
        )
    if not 0 <= value < SEED_LIMIT:
        raise ValueError(f"{name} must be an integer in [0, 2**64), got {value}")
    return value


def seed_from_generator(rng: np.random.Generator) -> int:
    """Return a 63-bit seed drawn from a Gymnasium ``np_random`` generator (for unseeded resets)."""
    return int(rng.integers(0, 2**63 - 1))


def normals_scalar(key: int, start: int, count: int) -> list[float]:
    """``count`` standard normal deviates of the stream ``key`` from deviate ``start`` (even).

    Box-Muller on counter-based uniforms: counter ``key + p`` gives one 64-bit draw whose high
    and low 32 bits are the uniforms ``u1, u2`` of the pair of deviates ``2p, 2p + 1``:
    ``r cos(2 pi u2), r sin(2 pi u2)`` with ``r = sqrt(-2 log(1 - u1))`` (32-bit uniforms reach
    6.7 standard deviations, enough for sensor noise; the sine from the cosine, which saves a
    transcendental). :func:`normals_array` gives the same numbers (within an ulp).
    """
    if start % 2 or count % 2:
        raise ValueError(f"start and count must be even, got {start!r} and {count!r}")
    out = []
    first = key + start // 2
    sqrt, log, cos_of = math.sqrt, math.log, math.cos  # local names: every reading draws these
    for counter in range(first, first + count // 2):
        x = (counter + _GOLDEN) & _MASK  # _splitmix64_int inlined
        x = ((x ^ (x >> 30)) * _M1) & _MASK
        x = ((x ^ (x >> 27)) * _M2) & _MASK
        x ^= x >> 31
        radius = sqrt(-2.0 * log(1.0 - (x >> 32) * _TO_UNIT_32))
        u2 = (x & _LOW_32) * _TO_UNIT_32
        cos = cos_of(_TWO_PI * u2)
        # one transcendental: the sign from u2 (|cos| <= 1 rounds to a square <= 1: no max)
        sin = sqrt(1.0 - cos * cos)
        out.append(radius * cos)
        out.append(radius * (sin if u2 < 0.5 else -sin))
    return out


def normals_array(keys: np.ndarray, start, count: int) -> np.ndarray:
    """``(N, count)`` normal deviates; row i is ``normals_scalar(keys[i], start[i], count)``."""
    return normals_columns(keys, start, count).T


def normals_columns(keys: np.ndarray, start, count: int) -> np.ndarray:
    """``(count, N)`` normal deviates: column i is ``normals_scalar(keys[i], start[i], count)``.

    The layout a batch of readings uses (a row per deviate, contiguous), computed in place:
    the same operations on the same doubles as :func:`normals_scalar`, so the same numbers up
    to numpy's vectorized ``log`` and ``cos``, which may differ from the C library's in the
    last bit.
    """
    keys = np.asarray(keys, dtype=np.uint64)
    first = keys + np.asarray(start, dtype=np.uint64) // np.uint64(2)
    bits = first + np.arange(count // 2, dtype=np.uint64).reshape(-1, *([1] * first.ndim))
    _splitmix64_array(bits, out=bits)
    low = bits & np.uint64(_LOW_32)
    bits >>= _S32
    radius = bits.astype(np.float64)
    radius *= _TO_UNIT_32
    np.subtract(1.0, radius, out=radius)
    np.log(radius, out=radius)
    radius *= -2.0
    np.sqrt(radius, out=radius)
    u2 = low.astype(np.float64)
    # 2 pi u2 in one product: scaling by 2**-32 is exact, so (low 2**-32) 2 pi = low (2 pi 2**-32)
    cos = u2 * (_TWO_PI * _TO_UNIT_32)
    np.cos(cos, out=cos)
    sin = cos * cos
    np.subtract(1.0, sin, out=sin)  # >= 0 exactly: |cos| <= 1 rounds to a square <= 1
    np.sqrt(sin, out=sin)
    # u2 >= 0.5: the lower half of the circle, sine negative (0.5 - u2 carries that sign, as
    # 2**31 - low does; at u2 = 0.5 the sine is zero either way)
    np.subtract(2.0**31, u2, out=u2)
    np.copysign(sin, u2, out=sin)
    out = np.empty((count, *first.shape))
    np.multiply(radius, cos, out=out[0::2])
    np.multiply(radius, sin, out=out[1::2])
    return out


def stream_key(u: float | np.ndarray):
    """Return a noise-stream key (an integer below 2**53, exact as a float) from a uniform draw."""
    return (
        np.floor(np.asarray(u) * 2.0**53) if isinstance(u, np.ndarray) else math.floor(u * 2.0**53)
    )
