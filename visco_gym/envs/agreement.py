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


# --- tactile tasks: the readings and the placements -----------------------------------------------
def zero_noise(task) -> dict:
    """Return the overrides that make a tactile task's sensor exact (no noise, no quantum)."""
    return {
        f"sensor.{q}.{k}": 0.0
        for q in task.config["sensor"]
        if q != "history"
        for k in ("noise", "resolution")
    }


def paired_steps(sim, twin, seed: int, policy=None) -> list:
    """Return ``(sim info, twin info)`` of every step of task ``seed``, the same actions in both.

    Random actions seeded by ``seed``, or ``policy``'s (:mod:`visco_gym.policies`) from the
    twin's observations: one plan serves both environments.
    """
    rng = np.random.default_rng(seed)
    sim.reset(seed=seed)
    obs, info = twin.reset(seed=seed)
    if policy is not None:
        policy.reset(twin.unwrapped, obs, info)
    steps = []
    while True:
        if policy is None:
            action = rng.uniform(-1, 1, sim.action_space.shape).astype(np.float32)
        else:
            action = policy.act(obs)
        obs, _, terminated, _, twin_info = twin.step(action)
        *_, sim_terminated, _, sim_info = sim.step(action)
        if sim_terminated != terminated:  # the task decides the timeline for both
            raise AssertionError(f"task {seed}: the simulation and the twin end apart")
        steps.append((sim_info, twin_info))
        if terminated:
            return steps


def zero_noise_episodes(family: str, twin_name: str, tasks: int) -> list:
    """Return :func:`paired_steps` of the seeded tasks ``0 .. tasks - 1``, random actions.

    In the PyBullet id ``family`` and its twin ``twin_name`` (without namespace), the sensor
    exact (:func:`zero_noise`).
    """
    import gymnasium as gym

    twin = gym.make(f"visco_gym/{twin_name}")
    exact = zero_noise(twin.unwrapped.task)
    sim, twin = (
        gym.make(f"visco_gym/{family}", **exact),
        gym.make(f"visco_gym/{twin_name}", **exact),
    )
    episodes = [paired_steps(sim, twin, seed) for seed in range(tasks)]
    sim.close()
    return episodes


def optimum_outcomes(family: str, twin_name: str, tasks: int) -> list:
    """Return the last ``(sim info, twin info)`` of the optimum's plans on tasks ``0 .. tasks - 1``.

    The optimum is the clairvoyant for a tactile task; its actions from the twin's
    observations are played in both, with the default sensor.
    """
    import gymnasium as gym

    from ..policies import OptimalPolicy

    sim, twin = gym.make(f"visco_gym/{family}"), gym.make(f"visco_gym/{twin_name}")
    outcomes = [paired_steps(sim, twin, seed, OptimalPolicy())[-1] for seed in range(tasks)]
    sim.close()
    return outcomes


def held_to_the_end(steps: list) -> bool:
    """Return whether both environments held the object up to the episode's last step."""
    return not (steps[-1][0]["dropped"] or steps[-1][1]["dropped"])


def reading_errors(steps: list, fields) -> list:
    """Return ``(field, relative error, sim value, twin value)`` of every reading of an episode.

    A twin's reading of exactly zero (the shear before the lift) is compared absolutely: its
    error is the simulation's value itself.
    """
    out = []
    for sim_info, twin_info in steps:
        for field in fields:
            s, t = sim_info[field], twin_info[field]
            error = abs(s) if t == 0.0 else abs(s / t - 1.0)
            out.append((field, error, s, t))
    return out


def placement_edge(info: dict) -> float:
    """Return how far the realized load lies inside the loads the twin admits (a share of them).

    Negative outside; a Tactile Preload placement's ``info`` at the carry (the load, N), or a
    Tactile Regrasp insertion's (the press fraction).
    """
    if "placement_low" in info:
        low, high, load = info["placement_low"], info["placement_high"], info["load"]
    else:
        low, high, load = info["insertion_low"], info["insertion_high"], info["press_fraction"]
    return min(load - low, high - load) / max(high - low, 1e-300)
