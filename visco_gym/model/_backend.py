"""Two array backends for the model's kernels: numpy arrays and plain Python floats.

The model's formulas are written once, as kernels that take a backend ``xp`` and use only
arithmetic and the functions below. Public functions validate their input and run the kernels
on numpy (:data:`NUMPY`); the single analytic environments run the same kernels on Python floats
(:data:`SCALAR`), which is ~20x faster than numpy on one configuration.
"""

from __future__ import annotations

import math

import numpy as np


def _scalar_cbrt(x: float) -> float:
    return math.copysign(abs(x) ** (1.0 / 3.0), x)


class _Scalar:
    """Plain-float versions of the few functions the kernels need."""

    sqrt = staticmethod(math.sqrt)
    exp = staticmethod(math.exp)
    expm1 = staticmethod(math.expm1)
    cbrt = staticmethod(getattr(math, "cbrt", _scalar_cbrt))
    hypot = staticmethod(math.hypot)
    abs = staticmethod(abs)
    minimum = staticmethod(min)
    maximum = staticmethod(max)
    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)
    log = staticmethod(math.log)
    floor = staticmethod(math.floor)
    inf = math.inf

    @staticmethod
    def where(condition, x, y):
        return x if condition else y

    @staticmethod
    def safe_divide(num, den):
        """num / den, and 0 where den == 0."""
        return num / den if den != 0 else 0.0

    @staticmethod
    def divide_or_inf(num, den):
        """num / den for den > 0, inf for den == 0 (callers rule out 0 / 0)."""
        return num / den if den > 0 else math.inf

    @staticmethod
    def capacity(a, b):
        """Largest s >= 0 keeping a + b s >= 0 when b < 0 (inf when b >= 0); a / -b may be < 0."""
        return a / -b if b < 0 else math.inf

    @staticmethod
    def interval(a, b):
        """The interval of s with a + b s >= 0, as (low, high); empty when low > high."""
        if b > 0:
            return -a / b, math.inf
        if b < 0:
            return -math.inf, a / -b
        return (-math.inf, math.inf) if a >= 0 else (math.inf, -math.inf)

    @staticmethod
    def ones_like(x):
        return 1.0


class _Numpy:
    """numpy versions; every function broadcasts."""

    sqrt = staticmethod(np.sqrt)
    exp = staticmethod(np.exp)
    expm1 = staticmethod(np.expm1)
    cbrt = staticmethod(np.cbrt)
    hypot = staticmethod(np.hypot)
    abs = staticmethod(np.abs)
    minimum = staticmethod(np.minimum)
    maximum = staticmethod(np.maximum)
    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)
    log = staticmethod(np.log)
    floor = staticmethod(np.floor)
    where = staticmethod(np.where)
    inf = np.inf

    @staticmethod
    def safe_divide(num, den):
        num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
        out = np.zeros(np.broadcast_shapes(num.shape, den.shape))
        return np.divide(num, den, out=out, where=den != 0)

    @staticmethod
    def divide_or_inf(num, den):
        num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
        out = np.full(np.broadcast_shapes(num.shape, den.shape), np.inf)
        return np.divide(num, den, out=out, where=den > 0)

    @staticmethod
    def capacity(a, b):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        out = np.full(np.broadcast_shapes(a.shape, b.shape), np.inf)
        return np.divide(a, -b, out=out, where=b < 0)

    @staticmethod
    def interval(a, b):
        a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
        low = np.divide(-a, b, out=np.full(a.shape, -np.inf), where=b > 0)
        high = np.divide(a, -b, out=np.full(a.shape, np.inf), where=b < 0)
        infeasible = (b == 0) & (a < 0)
        return np.where(infeasible, np.inf, low), np.where(infeasible, -np.inf, high)

    @staticmethod
    def ones_like(x):
        return np.ones(np.shape(x))


SCALAR = _Scalar()
NUMPY = _Numpy()
