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


# The builtins' results for two numbers, NaN and signed zeros alike (``max(x, y)`` is ``x``
# unless ``y > x``), without their generic calls: ~50 ns against ~140 on Python 3.11, and a
# single environment's step takes 5-10 of them.
def _scalar_maximum(x, y):
    return y if y > x else x


def _scalar_minimum(x, y):
    return y if y < x else x


class _Scalar:
    """Plain-float versions of the few functions the kernels need."""

    sqrt = staticmethod(math.sqrt)
    exp = staticmethod(math.exp)
    expm1 = staticmethod(math.expm1)
    cbrt = staticmethod(getattr(math, "cbrt", _scalar_cbrt))
    hypot = staticmethod(math.hypot)
    abs = staticmethod(abs)
    minimum = staticmethod(_scalar_minimum)
    maximum = staticmethod(_scalar_maximum)
    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)
    log = staticmethod(math.log)
    inf = math.inf

    @staticmethod
    def where(condition, x, y):
        return x if condition else y

    @staticmethod
    def safe_divide(num, den):
        """Return num / den, and 0 where den == 0."""
        return num / den if den != 0 else 0.0

    @staticmethod
    def divide_or_inf(num, den):
        """Return num / den for den > 0, inf for den == 0 (callers rule out 0 / 0)."""
        return num / den if den > 0 else math.inf

    @staticmethod
    def feasible_interval(constraints):
        """Return the s with ``a + b s >= 0`` for all ``(a, b)``: (low, high), empty if low>high."""
        low, high = -math.inf, math.inf
        for a, b in constraints:  # (comparisons: the builtins max and min cost twice as much)
            if b > 0:
                if (bound := -a / b) > low:
                    low = bound
            elif b < 0:
                if (bound := a / -b) < high:
                    high = bound
            elif a < 0:
                return math.inf, -math.inf
        return low, high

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
    where = staticmethod(np.where)
    inf = np.inf

    @staticmethod
    def safe_divide(num, den):
        num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
        if np.count_nonzero(den) == den.size:  # no zero (the common case): the plain quotient
            return num / den
        out = np.zeros(_shape_of(num, den))
        return np.divide(num, den, out=out, where=den != 0)

    @staticmethod
    def divide_or_inf(num, den):
        num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
        positive = den > 0
        if np.count_nonzero(positive) == positive.size:  # the common case: the plain quotient
            return num / den
        out = np.empty(_shape_of(num, den))
        out[...] = np.inf
        return np.divide(num, den, out=out, where=positive)

    @staticmethod
    def feasible_interval(constraints):
        stacked = _stack_pairs(constraints)
        if stacked is None:
            # the distinct shapes first: a batch's constraints share one or two
            shape = np.broadcast_shapes(*{np.shape(v) for pair in constraints for v in pair})
            size = len(constraints) * math.prod(shape)
        else:
            size = 0
        if size <= 1 << 17:  # a batch of environments: all constraints in one stack
            if stacked is None:
                a = np.empty((len(constraints), *shape))
                b = np.empty((len(constraints), *shape))
                for i, (a_i, b_i) in enumerate(constraints):
                    a[i], b[i] = a_i, b_i
            else:
                a, b = stacked
            return _Numpy.feasible_block(a, b)
        # a large grid (the optima): a running bound, no stack of hundreds of MB
        low, high = np.full(shape, -np.inf), np.full(shape, np.inf)
        infeasible = np.zeros(shape, dtype=bool)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # (as below)
            for a_i, b_i in constraints:
                a_i, b_i = np.asarray(a_i, dtype=float), np.asarray(b_i, dtype=float)
                ratio = -a_i / b_i
                np.maximum(low, np.where(b_i > 0, ratio, -np.inf), out=low)
                np.minimum(high, np.where(b_i < 0, ratio, np.inf), out=high)
                infeasible |= (b_i == 0) & (a_i < 0)
        return np.where(infeasible, np.inf, low), np.where(infeasible, -np.inf, high)

    @staticmethod
    def feasible_block(a, b):
        """:meth:`feasible_interval` of constraints stacked along the first axis of ``a``, ``b``.

        The bounds are the same whatever the constraints' order (a maximum, a minimum, an any).
        """
        # a coefficient b of ~1e-311 overflows a / b to inf, which is the right bound
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ratio = -a / b
            low = np.where(b > 0, ratio, -np.inf).max(axis=0)
            high = np.where(b < 0, ratio, np.inf).min(axis=0)
        free = b == 0  # a constraint P does not enter: infeasible where its a < 0
        if not np.count_nonzero(free):  # (none, as a rule: five operations saved)
            return low, high
        infeasible = (free & (a < 0)).any(axis=0)
        return np.where(infeasible, np.inf, low), np.where(infeasible, -np.inf, high)

    @staticmethod
    def ones_like(x):
        return np.ones(np.shape(x))


def _shape_of(a: np.ndarray, b: np.ndarray) -> tuple:
    """Return the broadcast shape of two arrays (equal shapes without ``np.broadcast_shapes``)."""
    return a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape)


def _stack_pairs(constraints):
    """Return the ``(a, b)`` stacks of constraints that are all arrays of one small shape.

    The common case of a batch of environments, in two calls; None for anything else (floats
    among them, shapes that broadcast, a grid too large to stack).
    """
    first = constraints[0][0]
    if type(first) is not np.ndarray or first.size * len(constraints) > 1 << 17:
        return None
    try:  # numpy refuses a list of arrays of different shapes (and of floats among arrays)
        a = np.array([pair[0] for pair in constraints], dtype=float)
        b = np.array([pair[1] for pair in constraints], dtype=float)
    except ValueError:
        return None
    if a.shape != b.shape or a.shape[1:] != first.shape:
        return None
    return a, b


SCALAR = _Scalar()
NUMPY = _Numpy()
