"""``vec_env: native``: SB3 over a task's own vector environment, bit for bit as DummyVecEnv."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from agents import config as agent_config
from agents.train import _model, make_vec_env, train
from agents.vec_env import StepInfo
from tests.agents.test_training import _config

ANALYTIC = [
    "visco_gym/PreloadAnalytic-v0",
    "visco_gym/RegraspAnalytic-v0",
    "visco_gym/TactilePreloadAnalytic-v0",
    "visco_gym/TactileRegraspAnalytic-v0",
]


@pytest.mark.parametrize("env_id", ANALYTIC)
def test_native_steps_as_dummy_vec_env_of_monitored_singles(env_id):
    """Seeded alike, 300 steps of random actions: the same observations, rewards, dones,
    terminal observations and episode lengths as SB3's DummyVecEnv bitwise, and every numeric
    ``info`` value of the singles' within 1e-12, relative and absolute.

    Why ``info`` is not bitwise: it holds the float64 physics, which the singles compute with
    the C library (``math``) and the native environment with numpy, whose SIMD ``exp`` and
    ``cbrt`` differ from the C library's by an ulp on some CPUs (measured on 2026-12-20, an
    Intel Xeon with AVX-512, numpy dispatch AVX512_SPR: ``cbrt`` differs on 51 % of inputs,
    ``exp`` on 5 %; on an X86_V3 CPU without AVX-512 they agreed). The float32 observations
    and rewards SB3 trains on absorb it; any change of the physics or the logic moves a value
    by far more than 1e-12 (see tests/envs/test_golden.py).
    """
    cfg = _config(env=env_id)
    dummy = make_vec_env({**cfg, "vec_env": "dummy"}, seed=7)
    native = make_vec_env({**cfg, "vec_env": "native"}, seed=7)
    assert np.array_equal(dummy.reset(), native.reset())
    rng = np.random.default_rng(0)
    done_seen = 0
    for _ in range(300):
        actions = rng.uniform(-1, 1, (4, *dummy.action_space.shape)).astype(np.float32)
        a, b = dummy.step(actions), native.step(actions)
        for x, y in zip(a[:3], b[:3], strict=True):
            assert np.array_equal(x, y)
        for info_a, info_b, done in zip(a[3], b[3], a[2], strict=True):
            numeric = [
                key
                for key, value in info_a.items()
                if isinstance(value, int | float | np.number)
                and key not in ("episode", "TimeLimit.truncated")  # (that one: below)
            ]
            assert "reward" in numeric
            for key in numeric:  # (a single's flags are bools, the vector's 0.0 or 1.0)
                expected = float(info_a[key])
                assert float(info_b[key]) == pytest.approx(expected, rel=1e-12, abs=1e-12), key
            if done:
                done_seen += 1
                assert np.array_equal(
                    info_a["terminal_observation"], info_b["terminal_observation"]
                )
                assert info_a["TimeLimit.truncated"] == info_b["TimeLimit.truncated"]
                assert info_a["episode"]["l"] == info_b["episode"]["l"]
                assert info_a["episode"]["r"] == pytest.approx(info_b["episode"]["r"], abs=1e-5)
                assert set(info_a) - {"episode"} <= set(info_b)  # every key of the singles'
    assert done_seen > 10
    dummy.close()
    native.close()


def test_ppo_trains_bit_for_bit_as_with_dummy_vec_env():
    """The same config and seed: after 1,024 PPO steps the policy's weights are identical."""
    weights = {}
    for kind in ("dummy", "native"):
        cfg = _config(vec_env=kind, timesteps=1024)
        torch.manual_seed(0)
        model = _model(cfg, make_vec_env(cfg, 3), 3, None)
        model.learn(1024)
        weights[kind] = [p.detach().clone() for p in model.policy.parameters()]
    assert all(torch.equal(x, y) for x, y in zip(weights["dummy"], weights["native"], strict=True))


def test_a_native_run_trains_and_evaluates(tmp_path):
    metrics = train(_config(vec_env="native", n_envs=16), tmp_path, 0, progress_bar=False)
    assert metrics["timesteps"] >= 2000 and metrics["evaluations"]


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"env": "visco_gym/Preload-v0"}, "'native' needs an analytic id"),
        ({"env": "visco_gym/TactileRegraspAnalytic-v0", "algorithm": "dagger"}, "use 'dummy'"),
    ],
)
def test_native_refuses_what_it_cannot_run(overrides, message):
    base = {"vec_env": "native", "hyperparameters": {}, **overrides}
    with pytest.raises(ValueError, match=message):
        agent_config.load(base)


def test_step_info_reads_the_vector_arrays_on_demand():
    vector = {"reward": np.array([0.5, 1.5]), "_reward": np.array([True, True])}
    vector |= {"sag": np.array([0.0, 2e-5]), "_sag": np.array([False, True])}
    first, second = StepInfo(vector, 0), StepInfo(vector, 1)
    assert first["reward"] == 0.5 and isinstance(first["reward"], float)
    assert "sag" not in first and second["sag"] == 2e-5
    with pytest.raises(KeyError):
        first["sag"]
    first["terminal_observation"] = np.zeros(2)
    twin = first.copy()
    twin["episode"] = {"r": 1.0}
    assert set(twin) == {"terminal_observation", "episode", "reward"} and "episode" not in first
    assert dict(first).keys() == {"terminal_observation", "reward"} and len(second) == 2
    with pytest.raises(KeyError, match="read-only"):
        del first["reward"]
