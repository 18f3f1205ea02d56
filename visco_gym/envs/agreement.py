"""Comparing episodes across environments of one task (simulated, fast-forwarded, analytic).

Used by the agreement tests and ``benchmarks/agreement.py``: play the same seeded task with
the same actions in two environments and ask whether the outcomes agree.
"""

from __future__ import annotations

import numpy as np

from ..tasks import BUILTIN


def twins() -> dict[str, str]:
    """Return each registered simulated id (without namespace) and its analytic twin's."""
    from ..registration import TASKS

    return {
        spec.simulated_id.split("/")[1]: spec.analytic_id.split("/")[1]
        for spec in TASKS.values()
        if spec.simulated_id is not None
    }


# each built-in PyBullet id's analytic twin (the table before 0.2; twins() has every task's)
TWINS = {s.simulated_id.split("/")[1]: s.analytic_id.split("/")[1] for s in BUILTIN if s.scene}


def play_episode(env, seed: int) -> dict:
    """Return the last ``info`` of an episode on task ``seed`` (random actions seeded by it)."""
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    while True:
        action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        *_, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return info


def play_policy(env, policy, seed: int) -> dict:
    """Return the last ``info`` of an episode on task ``seed`` played by a policy.

    ``policy`` has ``reset(env, obs, info)`` and ``act(obs)`` (:mod:`visco_gym.policies`).
    """
    obs, info = env.reset(seed=seed)
    policy.reset(env.unwrapped, obs, info)
    while True:
        obs, _, terminated, truncated, info = env.step(policy.act(obs))
        if terminated or truncated:
            return info


def reached_test(info: dict) -> bool:
    """Return whether an episode reached the test (a Preload episode tests what it holds)."""
    return not info["dropped"] and info.get("perturbed", True)


def same_outcome(a: dict, b: dict, rtol: float = 0.10) -> bool:
    """Return whether two episodes agree.

    They agree when both dropped the object, or both reached the test with G1-G3 within
    ``rtol`` of ``b``'s and the same survival.
    """
    if a["dropped"] and b["dropped"]:
        return True
    if not (reached_test(a) and reached_test(b)):
        return False
    close = all(abs(a[k] - b[k]) <= rtol * abs(b[k]) for k in ("G1", "G2", "G3"))
    return close and bool(a["survived"]) == bool(b["survived"])
