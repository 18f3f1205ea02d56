"""Forward-difference gradients from one batched evaluation, for L-BFGS-B's refinements."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def batched_forward_differences(
    objective: Callable, lower, upper, step: float
) -> Callable[..., tuple[float, np.ndarray]]:
    """Return ``fun(z, *args) -> (objective at z, its forward-difference gradient)``.

    For ``scipy.optimize.minimize(fun, x0, jac=True, method="L-BFGS-B", bounds=...)``: the
    scheme of L-BFGS-B's own finite differences (a step of ``step`` along each coordinate,
    taken backwards where forward would leave the bounds ``[lower, upper]``, each difference
    divided by the step as represented, ``(z + h) - z``), but ``objective(points, *args)``
    evaluates the point and its ``d`` displaced copies (a row each) in one vectorized call,
    where scipy calls it once per coordinate: ``d + 1`` calls, each about as dear.
    """

    def fun(z, *args) -> tuple[float, np.ndarray]:
        h = np.full(len(z), step)
        ahead = z + h
        backward = ((ahead < lower) | (ahead > upper)) & (h <= np.maximum(z - lower, upper - z))
        h[backward] *= -1.0
        f = objective(np.vstack([z, z + np.diag(h)]), *args)
        return float(f[0]), (f[1:] - f[0]) / ((z + h) - z)

    return fun
