"""Contract tests of the analytic environments (Gymnasium-Robotics style)."""

from __future__ import annotations

import pickle
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest

import visco_gym
from visco_gym.envs import analytic
from visco_gym.model.backend import NUMPY, SCALAR
from visco_gym.tasks.base import BATCH_BLOCK

from .contract import (
    check_env_without_warnings,
    check_info_and_reward_terms,
    check_runs_in_worker_processes,
)

ANALYTIC_IDS = [f"visco_gym/{name}" for name in visco_gym.ENVIRONMENTS if "Analytic" in name]


def _rollout(env, seed, steps, action_seed=0):
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, _info = env.step(action)
        out += [obs, reward, terminated, truncated]
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(obs)
    return out


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_gymnasium_check_env_without_warnings(env_id):
    check_env_without_warnings(env_id)


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_rgb_array_frames_headless(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    before = env.render()
    lift = np.ones(env.action_space.shape, dtype=np.float32)  # Preload: decide; Regrasp: lift
    for _ in range(100):
        *_, terminated, truncated, _ = env.step(lift)
        if terminated or truncated:
            break
    after = env.render()
    assert before.dtype == np.uint8 and before.shape == (240, 320, 3)
    assert not np.array_equal(before, after)  # the test's outcome appears


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_sb3_check_env(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(gym.make(env_id).unwrapped, warn=True)
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_same_seed_same_rollout_bitwise(env_id):
    a = _rollout(gym.make(env_id), seed=123, steps=30)
    b = _rollout(gym.make(env_id), seed=123, steps=30)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x, y)
    c = _rollout(gym.make(env_id), seed=124, steps=30)
    assert not np.array_equal(a[0], c[0])


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_the_caller_owns_every_observation_it_is_handed(env_id):
    """Writing into each observation a reset or a step returns changes nothing the environment
    returns later: the rollout stays an untouched twin's, value for value."""
    rng = np.random.default_rng(5)
    untouched, scribbled = gym.make(env_id), gym.make(env_id)
    kept, obs = untouched.reset(seed=9)[0], scribbled.reset(seed=9)[0]
    for _ in range(40):
        assert np.array_equal(obs, kept)
        # the caller's to write into (no observation reads 7: they lie in [-1, 1])
        obs[...] = 7.0
        action = rng.uniform(-1, 1, untouched.action_space.shape).astype(np.float32)
        a, b = untouched.step(action), scribbled.step(action)
        assert a[1:4] == b[1:4]
        kept, obs = a[0], b[0]
        if a[2] or a[3]:
            assert np.array_equal(obs, kept)
            obs[...] = 7.0
            kept, obs = untouched.reset()[0], scribbled.reset()[0]


def _play_on(env, actions) -> list[tuple]:
    """Step through ``actions``, resetting (unseeded) after each episode's end."""
    out = []
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(action)
        out.append((obs, reward, terminated))
        if terminated or truncated:
            out.append((env.reset()[0], 0.0, False))
    return out


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_environment_pickles_mid_episode(env_id):
    """Pickled after its first decision (Preload: before it, its only one), the copy plays the
    rest of the episode and the next ones (unseeded resets) exactly as the original."""
    env = gym.make(env_id)
    env.reset(seed=5)
    actions = np.random.default_rng(0).uniform(-1, 1, (60, *env.action_space.shape))
    actions = actions.astype(np.float32)
    if env.unwrapped.task.observe_state(env.unwrapped.state, SCALAR):  # a multi-step task
        assert not env.step(actions[0])[2]
    clone = pickle.loads(pickle.dumps(env))
    a, b = _play_on(env, actions[1:]), _play_on(clone, actions[1:])
    assert len(a) == len(b) > 60
    for (obs_a, r_a, done_a), (obs_b, r_b, done_b) in zip(a, b, strict=True):
        assert np.array_equal(obs_a, obs_b) and r_a == r_b and done_a == done_b


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_nan_action_is_a_value_error_and_out_of_bounds_is_clipped(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    bad = np.zeros(env.action_space.shape, dtype=np.float32)
    bad[0] = np.nan
    with pytest.raises(ValueError, match="action must be finite"):
        env.step(bad)
    with pytest.raises(ValueError, match="action must be finite"):
        env.step(np.full(env.action_space.shape, np.inf))
    with pytest.raises(ValueError, match="action must have shape"):
        env.step(np.zeros(7))
    env.reset(seed=0)
    big = np.full(env.action_space.shape, 3.0, dtype=np.float32)
    _, r_big, *_, info_big = env.step(big)
    assert info_big["action_clipped"] is True
    env.reset(seed=0)
    _, r_one, *_, info_one = env.step(np.ones(env.action_space.shape, dtype=np.float32))
    assert info_one["action_clipped"] is False
    assert r_big == r_one  # clipped to the bound


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_info_carries_metrics_survival_ages_and_reward_terms(env_id):
    env = gym.make(env_id)
    env.reset(seed=2)
    *_, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    for key in (
        "G1",
        "G2",
        "G3",
        "survived",
        "t_n",
        "t_t",
        "t_m",
        "time_used",
        "reward",
        "action_clipped",
    ):
        assert key in info
    assert np.isfinite([info["G1"], info["G2"], info["G3"]]).all()
    check_info_and_reward_terms(env_id)


def _step_infos(info: dict, final: bool) -> dict:
    """The numeric step ``info`` of a vector step: ``{key: (values, mask)}``.

    ``final``: SyncVectorEnv's ``SameStep`` layout, where a finished environment's step info
    is under ``final_info`` and the top level holds its next episode's reset info.
    """
    out = {}
    for key, value in info.items():
        if key.startswith("_") or key in ("final_obs", "final_info", "task"):
            continue
        out[key] = (np.asarray(value, dtype=float), np.asarray(info[f"_{key}"]))
    if final and "final_info" in info:
        done = info["_final_info"]
        for key, value in info["final_info"].items():
            if key.startswith("_"):
                continue
            values, mask = out.get(key, (np.zeros(len(done)), np.zeros(len(done), dtype=bool)))
            values = np.where(done, np.asarray(value, dtype=float), values)
            out[key] = (values, np.where(done, info["final_info"][f"_{key}"], mask))
    return out


# a sensor whose radius is not quantized and whose force is noiseless: the vector paths of a
# partly quantized, partly noisy reading (the defaults quantize and perturb every quantity)
MIXED_SENSOR = {"sensor.radius.resolution": 0.0, "sensor.force.noise": 0.0}
VECTOR_CASES = [
    *(pytest.param(env_id, {}, id=env_id) for env_id in ANALYTIC_IDS),
    *(
        pytest.param(env_id, MIXED_SENSOR, id=f"{env_id}-mixed-sensor")
        for env_id in ANALYTIC_IDS
        if "Tactile" in env_id
    ),
]


@pytest.mark.parametrize(("env_id", "overrides"), VECTOR_CASES)
@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_native_vector_env_equals_single_envs(env_id, overrides, mode):
    """Observations, rewards, flags and every numeric step ``info`` value of the native vector
    environment as a SyncVectorEnv of single ones, within 1e-12 (numpy's SIMD ``exp`` and
    ``cbrt`` differ from the C library's by an ulp on some CPUs, tests/envs/test_golden.py);
    and an ``info`` once returned (a reset's too) does not change when later steps restart
    episodes. Default configs, and the tactile ids with a sensor partly noiseless and partly
    unquantized."""
    n, steps = 5, 40
    vec = gym.make_vec(
        env_id,
        num_envs=n,
        vectorization_mode="vector_entry_point",
        autoreset_mode=mode,
        **overrides,
    )
    sync = gym.vector.SyncVectorEnv(
        [lambda: gym.make(env_id, **overrides) for _ in range(n)],
        autoreset_mode=gym.vector.AutoresetMode(mode),
    )
    rng = np.random.default_rng(1)
    obs_v, reset_info = vec.reset(seed=40)
    obs_s, _ = sync.reset(seed=40)
    assert np.array_equal(obs_v, obs_s)
    task_at_reset = {key: np.array(value) for key, value in reset_info["task"].items()}
    returned, expected = [], []
    done_seen = 0
    for _ in range(steps):
        actions = rng.uniform(-1.2, 1.2, vec.action_space.shape).astype(np.float32)
        out_v, out_s = vec.step(actions), sync.step(actions)
        for a, b in zip(out_v[:4], out_s[:4], strict=True):
            assert np.allclose(a, b, rtol=1e-12, atol=0), (a, b)
        done_seen += int((out_s[2] | out_s[3]).sum())
        info_v, info_s = out_v[4], _step_infos(out_s[4], mode == "SameStep")
        assert set(info_s) <= set(info_v)
        if "final_info" in out_s[4]:  # Gymnasium's SameStep layout holds the step's info too
            assert np.array_equal(info_v["_final_info"], out_s[4]["_final_info"])
            done, final_s = out_s[4]["_final_info"], out_s[4]["final_info"]
            for key in (k for k in final_s if not k.startswith("_")):
                got = np.asarray(info_v["final_info"][key], dtype=float)[done]
                want = np.asarray(final_s[key], dtype=float)[done]
                assert np.allclose(got, want, rtol=1e-12, atol=1e-12), key
        returned.append(info_v)
        expected.append(info_s)
    assert done_seen >= n  # episodes ended and restarted within the steps
    assert {"reward", "time_used"} <= set().union(*expected)
    for key, values in task_at_reset.items():  # the reset's episodes, restarted since
        assert np.array_equal(reset_info["task"][key], values), key
    for info_v, info_s in zip(returned, expected, strict=True):  # after every later step
        for key, (values, mask) in info_s.items():
            assert np.array_equal(info_v[f"_{key}"], mask), key
            got = np.asarray(info_v[key], dtype=float)[mask]
            assert np.allclose(got, values[mask], rtol=1e-12, atol=1e-12), (key, got, values)


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_a_vector_env_draws_ahead_what_its_task_asks_and_refuses_a_queue_of_none(
    env_id, monkeypatch
):
    """The restart queue's depth is the task's ``episodes_ahead`` (a performance setting: the
    episodes are the same whatever it is, see the test below): a positive number for every
    batch size, at most 64 for a batch and BATCH_BLOCK for one environment, and a task that
    asks for no episode ahead (or not an integer) gets a ValueError naming its method and the
    value, not a division by zero at the first restart."""
    for n in (1, 7, 256, 1024, 2048, 10_000):
        vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
        ahead = vec.unwrapped._ahead
        assert ahead == vec.unwrapped.task.episodes_ahead(n)
        # (one environment: a single environment's blocks, up to BATCH_BLOCK for batch starts)
        limit = BATCH_BLOCK if n == 1 else 64
        assert isinstance(ahead, int) and 1 <= ahead <= limit, (n, ahead)
    task_class = type(vec.unwrapped.task)
    monkeypatch.setattr(task_class, "episodes_ahead", lambda self, num_envs: np.int64(2))
    vec = gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point")
    assert vec.unwrapped._ahead == 2 and type(vec.unwrapped._ahead) is int  # numpy's too
    assert gym.make(env_id).unwrapped._draw_limit == 2  # a single env's blocks grow to it
    for bad in (0, -3, 2.5, True, np.int64(0)):
        monkeypatch.setattr(task_class, "episodes_ahead", lambda self, num_envs, v=bad: v)
        pattern = rf"episodes_ahead\(4\) must be a positive.*{re.escape(repr(bad))}"
        with pytest.raises(ValueError, match=pattern):
            gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point")
        pattern = rf"episodes_ahead\(1\) must be a positive.*{re.escape(repr(bad))}"
        with pytest.raises(ValueError, match=pattern):
            gym.make(env_id)


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_a_single_env_draws_its_episodes_in_doubling_blocks_and_they_are_the_scalar_draws(
    env_id, monkeypatch
):
    """A single environment draws its episodes in blocks (``next_episode``: one numpy pass
    for a block's uniforms, then ``prepare_episodes``; a block of ``BATCH_STARTS`` or more of
    a task with ``batch_starts`` drawn whole on numpy, its initial states and observations
    too): every episode is the one the scalar counter-based draw gives for its key and
    counter, bitwise and of the same types, through the doubling blocks, a new seed mid-block
    and a first unseeded reset; the blocks double from one after a seed up to the task's
    ``episodes_ahead(1)``, so an environment reseeded at every reset never draws a block (each
    episode costs one scalar draw, as before blocks)."""
    from visco_gym.tasks.rng import uniforms_scalar

    env = gym.make(env_id)
    task = env.unwrapped.task
    blocks = []
    prepare = type(task).prepare_episodes
    monkeypatch.setattr(
        type(task),
        "prepare_episodes",
        lambda self, episodes: (blocks.append(len(episodes)), prepare(self, episodes))[1],
    )

    def expect(key, episode):
        """The episode under way is the scalar draw's: its parameters, initial state and
        episode observation, each value of the same type (an int stays an int) and number
        (a reading history as the float32 observation entries it shows)."""
        base = env.unwrapped
        params = task.sample(uniforms_scalar(key, episode, task.random_slots))
        observed = task.observe_episode(params, SCALAR)
        starts = (
            (params, base.params),
            (task.initial_state(params, SCALAR), base.state),
            (dict(enumerate(observed)), dict(enumerate(base._episode_obs))),
        )
        for want, got in starts:
            assert list(got) == list(want), (key, episode)
            for name, value in want.items():
                if name == "history":
                    assert [type(v) for v in got[name]] == [type(v) for v in value]
                    assert np.array_equal(np.float32(got[name]), np.float32(value))
                else:
                    assert type(got[name]) is type(value) and got[name] == value, (name, episode)

    env.reset(seed=11)
    expect(11, 0)
    played = 2 * task.episodes_ahead(1) + 64  # through the largest block, and into the next
    for episode in range(1, played):
        env.reset()
        expect(11, episode)
    size, doubling = 1, []
    while sum(doubling) < played - 1:  # the blocks after the first episode's: 2, 4, ...
        size = min(2 * size, task.episodes_ahead(1))
        doubling.append(size)
    assert blocks == doubling
    if task.batch_starts:  # the built-in tasks but Regrasp: their large blocks on numpy
        assert max(blocks) >= analytic.BATCH_STARTS
    blocks.clear()
    env.reset(seed=11)  # a seed mid-block: its episodes again, from a block of one
    expect(11, 0)
    for episode in range(1, 5):
        env.reset()
        expect(11, episode)
    assert blocks == [2, 4]
    blocks.clear()
    for seed in range(30):  # reseeded every episode: one scalar draw each, no block
        env.reset(seed=seed)
        expect(seed, 0)
    assert blocks == []
    fresh = gym.make(env_id)
    fresh.reset()  # unseeded: a key from np_random, its episodes counted from 0
    key = fresh.unwrapped._key
    for episode in range(1, 10):
        fresh.reset()
        assert fresh.unwrapped.params == task.sample(
            uniforms_scalar(key, episode, task.random_slots)
        )


@pytest.mark.parametrize(("ahead", "direct"), [(1, None), (3, None), (None, None), (3, 2)])
@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_the_episodes_a_vector_env_draws_ahead_are_the_single_envs_episodes(
    env_id, ahead, direct, monkeypatch
):
    """Restarts take their episodes from a queue drawn ahead (``_refill``): with one episode
    ahead (a draw at every restart), three (a draw every few steps, each environment at its
    own place in it), the default, and three with batches of two restarts or more drawn
    directly (``DIRECT_DRAW``, the queue bypassed now and then), over many episodes per
    environment, the vector environment plays its single environments' episodes, step by step
    (``NextStep``); a new seed mid-way discards the episodes drawn ahead for the old one, and
    so does an unseeded reset (its streams are the keys it drew, ``_keys``)."""
    n = 4
    if direct is not None:
        monkeypatch.setattr(analytic, "DIRECT_DRAW", direct)
    vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    if ahead is not None:
        vec.unwrapped._ahead = ahead
    singles = [gym.make(env_id) for _ in range(n)]
    rng = np.random.default_rng(5)

    def play(seed, steps) -> int:
        obs, _ = vec.reset(seed=seed)
        seeds = [int(key) for key in vec.unwrapped._keys] if seed is None else range(seed, seed + n)
        assert np.array_equal(
            obs, np.stack([env.reset(seed=s)[0] for env, s in zip(singles, seeds, strict=True)])
        )
        finished, ended = [False] * n, 0
        for _ in range(steps):
            actions = rng.uniform(-1, 1, vec.action_space.shape).astype(np.float32)
            obs, reward, terminated, truncated, _ = vec.step(actions)
            for i, env in enumerate(singles):  # a finished environment's next step resets it
                if finished[i]:
                    want, want_reward, want_done = env.reset()[0], 0.0, False
                else:
                    want, want_reward, done, cut, _ = env.step(actions[i])
                    want_done = done or cut
                assert np.allclose(obs[i], want, rtol=1e-12, atol=0), (i, obs[i], want)
                assert np.isclose(reward[i], want_reward, rtol=1e-12, atol=0)
                assert bool(terminated[i] or truncated[i]) == want_done
                finished[i] = want_done
                ended += want_done
        return ended

    ended = play(21, 150)
    assert ended >= 8 * n, ended  # restarts enough to draw a queue of 1 or 3 again and again
    play(500, 40)  # a new seed, with the old one's episodes drawn ahead
    play(None, 40)


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_a_step_returns_new_arrays_for_the_state_it_changes(env_id):
    """The native vector environment writes restarted episodes into the state arrays a step
    returns (those no ``info`` holds), so a task's ``transition`` must return new arrays for
    the entries it changes: two transitions from the same state and actions give distinct
    arrays, which share no memory with the parameters, the state before or each other; over
    a dozen steps of every phase of the episodes."""
    vec = gym.make_vec(env_id, num_envs=6, vectorization_mode="vector_entry_point")
    env = vec.unwrapped
    vec.reset(seed=3)
    rng = np.random.default_rng(0)
    changed = set()
    for _ in range(12):
        actions = rng.uniform(-1, 1, vec.action_space.shape)
        unit = tuple(np.array(actions.T, dtype=float))
        inputs = [*env._params.values(), *env._state.values()]
        first, second = (
            env.task.transition(env._params, env._state, unit, NUMPY)[0] for _ in range(2)
        )
        new = {key: value for key, value in first.items() if value is not env._state[key]}
        for key, value in new.items():
            assert type(value) is np.ndarray and value.flags.owndata, key
            assert value is not second[key], key
            assert not any(np.shares_memory(value, x) for x in inputs), key
            others = (v for k, v in new.items() if k != key)
            assert not any(np.shares_memory(value, v) for v in others), key
        changed |= set(new)
        vec.step(actions)
    assert changed == set(env._state)  # every entry changed at some step (none for Preload)


@pytest.mark.parametrize("env_id", ANALYTIC_IDS)
def test_async_vector_env_and_subproc_vec_env(env_id):
    check_runs_in_worker_processes(env_id)


def test_bad_construction_arguments():
    with pytest.raises(ValueError, match="unknown config key 'colour'"):
        gym.make("visco_gym/PreloadAnalytic-v0", colour=1)
    with pytest.raises(ValueError, match="render_mode must be None or 'rgb_array', got 'human'"):
        visco_gym.envs.PreloadAnalyticEnv(render_mode="human")
    with pytest.raises(ValueError, match="num_envs must be a positive integer"):
        gym.make_vec(
            "visco_gym/PreloadAnalytic-v0", num_envs=0, vectorization_mode="vector_entry_point"
        )
    with pytest.raises(ValueError, match="autoreset_mode"):
        gym.make_vec(
            "visco_gym/PreloadAnalytic-v0",
            num_envs=2,
            vectorization_mode="vector_entry_point",
            autoreset_mode="Never",
        )
    env = gym.make("visco_gym/PreloadAnalytic-v0")
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        env.unwrapped.step(np.zeros(3))


@pytest.mark.parametrize("bad", [2**64, 2**64 + 5, -1, True, 1.5, "3"])
def test_a_seed_outside_64_bits_is_an_error_naming_it_and_changes_nothing(bad):
    """A seed keys 64-bit counters: one at or above 2**64 used to wrap onto a smaller seed's
    tasks (2**64 + 5 played seed 5's), a negative one reached Gymnasium's own error. Now each is
    a ValueError naming the seed and its value, and the environment goes on as if never
    called; the largest seed plays tasks of its own."""
    env = gym.make("visco_gym/TactilePreloadAnalytic-v0")
    first, _ = env.reset(seed=5)
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*64\), got "):
        env.reset(seed=bad)
    after, _ = env.reset()  # the episode after seed 5's first, as without the bad call
    fresh = gym.make("visco_gym/TactilePreloadAnalytic-v0")
    fresh.reset(seed=5)
    assert np.array_equal(after, fresh.reset()[0])
    largest, _ = env.reset(seed=2**64 - 1)
    assert not np.array_equal(largest, env.reset(seed=2**64 - 1 - 2**63)[0])
    assert not np.array_equal(largest, first)


def test_vector_seeds_near_2_to_the_64_lists_and_numpy_ints_are_the_single_envs_seeds():
    """``reset(seed=s)`` seeds the environments s, s + 1, ...: up to the last seed below 2**64
    (above 2**63 it used to overflow numpy's int64), and one more is an error naming the
    bound; a list seeds each environment (the docstring's promise, which Gymnasium's own seeding
    refused), a bad entry named by its place; numpy integers are seeds too."""
    n = 3
    vec = gym.make_vec(
        "visco_gym/TactilePreloadAnalytic-v0", num_envs=n, vectorization_mode="vector_entry_point"
    )
    single = gym.make("visco_gym/TactilePreloadAnalytic-v0")

    def singles(seeds):
        return np.stack([single.reset(seed=int(s))[0] for s in seeds])

    top = 2**64 - n
    assert np.array_equal(vec.reset(seed=top)[0], singles(range(top, top + n)))
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*64 - 3\]"):
        vec.reset(seed=top + 1)
    seeds = [7, 2**63 + 1, 0]
    assert np.array_equal(vec.reset(seed=seeds)[0], singles(seeds))
    assert np.array_equal(vec.reset(seed=np.int64(11))[0], singles([11, 12, 13]))
    assert np.array_equal(vec.reset(seed=[np.uint64(4), 9, 2])[0], singles([4, 9, 2]))
    # an unseeded reset after a list seed repeats itself
    vec.reset(seed=seeds)
    again, _ = vec.reset()
    vec.reset(seed=seeds)
    assert np.array_equal(again, vec.reset()[0])
    with pytest.raises(ValueError, match=r"seed\[1\] must be an integer in \[0, 2\*\*64\), got -2"):
        vec.reset(seed=[1, -2, 3])
    with pytest.raises(ValueError, match="seed must be an int or a list of 3 ints"):
        vec.reset(seed=[1, 2])


def test_config_file_reaches_the_environment(tmp_path):
    path = tmp_path / "heavy.yaml"
    path.write_text("object:\n  mass: 2.0\n")
    env = gym.make("visco_gym/PreloadAnalytic-v0", config=str(path), hold_time=1.5)
    _, info = env.reset(seed=0)
    assert info["task"]["mass"] == 2.0 and info["task"]["hold_time"] == 1.5


@pytest.mark.parametrize("extra", [1, -1])
def test_vector_observation_layout_that_does_not_add_up_is_an_error(extra):
    """A task whose observation entries do not add up to its observation space is refused
    with both counts, rather than returning a shifted or padded observation."""
    env = gym.make_vec(
        "visco_gym/TactilePreloadAnalytic-v0", num_envs=3, vectorization_mode="vector_entry_point"
    )
    task = env.unwrapped.task
    observe = task.observe_state

    def skewed(state, xp):
        entries = observe(state, xp)
        return [*entries, entries[0]] if extra > 0 else entries[1:]

    task.observe_state = skewed
    size = task.observation_space.shape[0]
    with pytest.raises(ValueError, match=f"add up to {size + extra}, .* has {size}"):
        env.reset(seed=0)
