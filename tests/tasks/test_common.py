"""Helpers shared by the tasks: a batch's block draws and normalizations against one by one."""

from __future__ import annotations

import numpy as np
import pytest

from visco_gym.model.backend import NUMPY
from visco_gym.tasks import common

DECLARED = {
    "linear": [("a", (0.5, 2.0), False), ("b", (-3.0, 1.0), False)],
    "log": [("a", (0.05, 20.0), True), ("b", (1e-3, 1.0), True)],
    "mixed": [("a", (0.5, 2.0), False), ("b", (0.05, 20.0), True)],
    "fixed linear": [("a", (0.5, 2.0), False), ("b", (3.0, 3.0), False)],
    "fixed log": [("a", (0.05, 20.0), True), ("b", (3.0, 3.0), True)],
}


def _observed(entries):
    out = common.ObservedQuantities()
    out.extend(entries)
    return out


@pytest.mark.parametrize("kind", sorted(DECLARED))
def test_block_draws_and_normalizations_equal_one_quantity_at_a_time(kind):
    """Bitwise: the batch's block path is the same operations on the same numbers as draw and
    to_unit quantity by quantity (the released episodes must not change)."""
    entries = DECLARED[kind]
    observed = _observed(entries)
    u = np.random.default_rng(4).random((len(entries) + 2, 257))  # spare slots after them
    params = common.draw_observed(observed, u)
    for i, (name, bounds, log) in enumerate(entries):
        assert np.array_equal(params[name], common.draw(u[i], bounds, log))
    units = common.observe_quantities(observed, params, NUMPY)
    assert len(units) == len(entries)
    for (name, bounds, log), unit in zip(entries, units, strict=True):
        assert np.array_equal(unit, common.to_unit(params[name], bounds, log, NUMPY))
    uniform_block = kind in ("linear", "log", "fixed linear", "fixed log")
    assert (observed.draw_rows(u) is not None) == uniform_block  # which path ran
    assert (observed.unit_rows(params) is not None) == (kind in ("linear", "log"))


def test_resolve_observed_reads_the_bounds_from_the_config():
    config = {"object": {"mass": [0.1, 0.5]}, "gamma": [0.25, 4.0]}
    observed = common.resolve_observed(
        config, (("mass", ("object", "mass"), False), ("gamma", ("gamma",), True))
    )
    assert isinstance(observed, common.ObservedQuantities)
    assert list(observed) == [("mass", [0.1, 0.5], False), ("gamma", [0.25, 4.0], True)]
