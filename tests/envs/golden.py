"""Golden rollouts: every registered id's behaviour, recorded once, compared after refactors.

``python -m tests.envs.golden --out FILE`` (from the repository root) records 50 seeded
episodes per id (random actions seeded by the episode's seed) and, for the ids with a native
vector environment, 40 steps of a 50-environment vector run. The reference,
``tests/envs/data/golden.json.gz``, was recorded so with the code of that commit.
The data were recorded on commit 719405d, before the task interface of issue 9, and must not be
re-recorded to make a refactor pass: :mod:`tests.envs.test_golden` compares against them
(bitwise for the analytic ids, within 1e-9 for PyBullet).
"""

from __future__ import annotations

import gzip
import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np

import visco_gym  # noqa: F401  (registers the ids)

PATH = Path(__file__).parent / "data" / "golden.json.gz"
SEEDS = range(50)
ANALYTIC = ("visco_gym/PreloadAnalytic-v0", "visco_gym/RegraspAnalytic-v0")
SIMULATED = ("visco_gym/Preload-v0", "visco_gym/Regrasp-v0")
VECTOR_ENVS, VECTOR_STEPS = 50, 40


def _numbers(mapping: dict) -> dict:
    """The numeric entries of an info dict, lists flattened, bools as 0/1 (JSON-ready)."""
    out = {}
    for key, value in mapping.items():
        if isinstance(value, bool | int | float | np.bool_ | np.number):
            out[key] = float(value)
        elif isinstance(value, list | tuple | np.ndarray):
            arr = np.asarray(value)
            if arr.dtype.kind in "biuf":
                out[key] = [float(v) for v in arr.ravel()]
    return out


def _finite(x):
    """JSON has no inf or NaN: infinities become strings."""
    if isinstance(x, list):
        return [_finite(v) for v in x]
    return x if math.isfinite(x) else repr(x)


def rollout(env_id: str, seed: int) -> dict:
    """One seeded episode: reset info, then per step the observation, reward, flags and info."""
    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    steps = []
    record = {"reset_obs": obs.astype(float).tolist(), "task": _numbers(info["task"])}
    while True:
        action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        steps.append(
            {
                "obs": obs.astype(float).tolist(),
                "reward": float(reward),
                "terminated": bool(terminated),
                "truncated": bool(truncated),
                "info": {k: _finite(v) for k, v in _numbers(info).items()},
            }
        )
        if terminated or truncated:
            break
    env.close()
    record["steps"] = steps
    return record


def vector_rollout(env_id: str) -> dict:
    """A native vector run: 50 environments seeded 0..49, 40 steps of seeded random actions."""
    vec = gym.make_vec(env_id, num_envs=VECTOR_ENVS, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(12345)
    obs, _ = vec.reset(seed=0)
    out = {"obs": [obs.astype(float).tolist()], "reward": [], "terminated": []}
    for _ in range(VECTOR_STEPS):
        actions = rng.uniform(-1, 1, vec.action_space.shape).astype(np.float32)
        obs, reward, terminated, _, _ = vec.step(actions)
        out["obs"].append(obs.astype(float).tolist())
        out["reward"].append(reward.tolist())
        out["terminated"].append(terminated.astype(float).tolist())
    vec.close()
    return out


def record_all() -> dict:
    data = {"episodes": {}, "vector": {}}
    for env_id in (*ANALYTIC, *SIMULATED):
        data["episodes"][env_id] = [rollout(env_id, seed) for seed in SEEDS]
    for env_id in ANALYTIC:
        data["vector"][env_id] = vector_rollout(env_id)
    return data


def load() -> dict:
    with gzip.open(PATH, "rt") as f:
        return json.load(f)


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description="record golden rollouts (never over the data)")
    parser.add_argument("--out", type=Path, required=True, help="file to write (.json.gz)")
    out = parser.parse_args().out
    if out.resolve() == PATH.resolve():
        parser.error(f"{PATH} holds the reference recorded before the refactor: write elsewhere")
    with gzip.open(out, "wt") as f:
        json.dump(record_all(), f)
    print(f"wrote {out} ({out.stat().st_size / 1e3:.0f} kB)")
