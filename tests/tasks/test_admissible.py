"""An admissible config always runs; an inadmissible one is refused by the schema.

Every numeric leaf of every built-in task's schema is set, one at a time, to each finite end
of its admissible interval (a range also to the whole interval). The environment either refuses
it at construction with a ``ValueError`` naming the key, or plays whole episodes with finite
observations and rewards (RuntimeWarnings are errors in this suite, so a 0/0 fails too).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import visco_gym  # noqa: F401
from visco_gym.tasks import BUILTIN


def _leaves(schema: dict, prefix: tuple = ()):
    for key, value in schema.items():
        if isinstance(value, dict):
            yield from _leaves(value, (*prefix, key))
        else:
            yield ".".join((*prefix, key)), value


def _extremes(param) -> list:
    ends = [b for b in (param.low, param.high) if math.isfinite(b)]
    if param.kind == "float":
        return ends
    if param.kind == "int":
        return [int(b) for b in ends]
    if param.kind == "range":
        return ends + ([[param.low, param.high]] if len(ends) == 2 else [])
    if param.kind == "floats":
        return [[b] * param.length for b in ends]
    return []


CASES = [
    (spec.analytic_id, key, value)
    for spec in BUILTIN
    for key, param in _leaves(spec.task_class.schema)
    for value in _extremes(param)
]


@pytest.mark.parametrize(("env_id", "key", "value"), CASES, ids=lambda x: str(x))
def test_every_config_at_its_bounds_runs_or_is_refused(env_id, key, value):
    try:
        env = gym.make(env_id, **{key: value})
    except ValueError as error:
        assert f"'{key.split('.')[0]}" in str(error) or key in str(error), str(error)
        return
    for seed in range(2):
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for _ in range(100_000):  # the longest admissible episode has 40,000 decisions
            obs, reward, terminated, truncated, _ = env.step(
                rng.uniform(-1, 1, env.action_space.shape)
            )
            assert math.isfinite(reward) and np.isfinite(obs).all()
            if terminated or truncated:
                break
        else:
            pytest.fail(f"{env_id} with {key}={value!r}: no episode end in 100,000 steps")


def test_releasing_the_grasp_during_a_move_is_refused_not_a_crash():
    """The defect of issue 9: hold_fraction 0 was admitted, then divided by zero."""
    with pytest.raises(ValueError, match=r"'regrasp.hold_fraction': must lie in \(0, 1\]"):
        gym.make("visco_gym/RegraspAnalytic-v0", **{"regrasp.hold_fraction": 0.0})
    env = gym.make("visco_gym/RegraspAnalytic-v0", **{"regrasp.hold_fraction": 1e-6})
    env.reset(seed=0)
    env.step(np.array([1.0, 0.0]))  # lift, then a move with the grasp barely held: it drops
    *_, terminated, _, info = env.step(np.array([0.0, 1.0]))
    assert terminated and info["dropped"]
