"""Contract tests of the PyBullet environments (Gymnasium-Robotics style)."""

from __future__ import annotations

import gc
import pickle
import resource

import gymnasium as gym
import numpy as np
import pybullet
import pytest

import visco_gym
from visco_gym.model.backend import SCALAR

from .contract import (
    check_env_without_warnings,
    check_info_and_reward_terms,
    check_runs_in_worker_processes,
)

pytestmark = pytest.mark.heavy(195)  # seconds under -n 2: run first (tests/conftest.py)

SIMULATED_IDS = [f"visco_gym/{name}" for name in visco_gym.SIMULATED]


def _actions(env, seed, n):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1, 1, env.action_space.shape).astype(np.float32) for _ in range(n)]


def _episode(env, seed, actions):
    """Observations, rewards and infos of one episode played with the given actions."""
    obs, _ = env.reset(seed=seed)
    out = [(obs, 0.0, {})]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs, reward, info))
        if terminated or truncated:
            break
    return out


def _client(env) -> int:
    return env.unwrapped.scene.sim.client_id


@pytest.mark.parametrize("env_id", SIMULATED_IDS)
def test_gymnasium_and_sb3_check_env(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    check_env_without_warnings(env_id)
    env = gym.make(env_id)
    sb3_check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id", SIMULATED_IDS)
def test_same_seed_same_rollout(env_id):
    a, b = gym.make(env_id), gym.make(env_id)
    actions = _actions(a, 0, 40)
    first, second = _episode(a, 11, actions), _episode(b, 11, actions)
    _episode(a, 12, actions)  # another episode in between: the world is rebuilt at reset
    replay = _episode(a, 11, actions)
    for other in (second, replay):
        assert len(other) == len(first)
        for (obs_1, r_1, info_1), (obs_2, r_2, info_2) in zip(first, other, strict=True):
            assert np.array_equal(obs_1, obs_2)
            assert r_2 == pytest.approx(r_1, abs=1e-9)
            for key in ("G1", "G2", "G3", "displacement"):
                if key in info_1:
                    assert info_2[key] == pytest.approx(info_1[key], rel=1e-9, abs=1e-12)
    other = _episode(a, 12, actions)  # another seed: another task, another episode
    assert not np.array_equal(other[0][0], first[0][0])
    assert [r for _, r, _ in other] != [r for _, r, _ in first]
    a.close()
    b.close()


@pytest.mark.parametrize("env_id", SIMULATED_IDS)
def test_pickles_mid_episode_and_goes_on_as_the_original(env_id):
    """Pickled after its first decisions, the copy replays them in a new world and plays the
    rest of the episode as the original does (within 1e-9)."""
    env = gym.make(env_id).unwrapped
    actions = _actions(env, 4, 40)
    env.reset(seed=7)
    steps_before = 2 if env.task.observe_state(env.state, SCALAR) else 0  # Regrasp: mid-episode
    for action in actions[:steps_before]:
        assert not env.step(action)[2]
    clone = pickle.loads(pickle.dumps(env))
    rest = []
    for copy in (env, clone):
        played = []
        for action in actions[steps_before:]:
            obs, reward, terminated, truncated, info = copy.step(action)
            played.append((obs, reward, info.get("G1", 0.0)))
            if terminated or truncated:
                break
        rest.append(played)
    assert len(rest[0]) == len(rest[1]) >= 1
    for (obs_a, r_a, g_a), (obs_b, r_b, g_b) in zip(*rest, strict=True):
        assert np.array_equal(obs_a, obs_b)
        assert r_b == pytest.approx(r_a, abs=1e-9) and g_b == pytest.approx(g_a, rel=1e-9)
    env.close()
    clone.close()


@pytest.mark.parametrize("env_id", SIMULATED_IDS)
def test_info_keys_and_reward_terms(env_id):
    check_info_and_reward_terms(env_id, seeds=range(2))


def test_config_file_reaches_the_simulation(tmp_path):
    """A YAML config reaches the PyBullet environment and its world: a heavier object sags more."""
    path = tmp_path / "heavy.yaml"
    path.write_text("object:\n  mass: 0.45\nhold_time: 1.0\n")
    light = gym.make("visco_gym/Preload-v0", object={"mass": 0.15}, hold_time=1.0)
    heavy = gym.make("visco_gym/Preload-v0", config=str(path))
    firm = np.array([-0.5, 0.0, 0.6], dtype=np.float32)  # 4 s preload, centred, 9.4 N
    sags = []
    for env, mass in ((light, 0.15), (heavy, 0.45)):
        _, start = env.reset(seed=0)
        assert start["task"]["mass"] == mass and start["task"]["hold_time"] == 1.0
        info = env.step(firm)[4]
        assert not info["dropped"]
        sags.append(info["sag"])
        env.close()
    assert sags[1] > 2.5 * sags[0]  # the sag is m g / sum K_t: three times the mass


@pytest.mark.parametrize("env_id", SIMULATED_IDS)
def test_pickles_and_closes(env_id):
    env = gym.make(env_id).unwrapped
    actions = _actions(env, 1, 40)
    clone = pickle.loads(pickle.dumps(env))
    assert _episode(clone, 3, actions)[-1][1] == pytest.approx(
        _episode(env, 3, actions)[-1][1], abs=1e-9
    )
    client = _client(env)
    env.close()
    assert pybullet.getConnectionInfo(client)["isConnected"] == 0
    clone.close()


@pytest.mark.parametrize("env_id", SIMULATED_IDS)
def test_bad_actions_render_modes_and_clipping(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8 and frame.std() > 5
    shape = env.action_space.shape
    with pytest.raises(ValueError, match="action must be finite"):
        env.step(np.full(shape, np.nan))
    with pytest.raises(ValueError, match="action must be finite"):
        env.step(np.full(shape, np.inf))
    *_, info = env.step(np.full(shape, 2.0))
    assert info["action_clipped"] is True
    env.close()
    with (
        pytest.warns(UserWarning, match="not in the possible render_modes"),
        pytest.raises(ValueError, match="render_mode must be None, 'rgb_array' or 'human'"),
    ):
        gym.make(env_id, render_mode="video")


@pytest.mark.parametrize("env_id", SIMULATED_IDS)
def test_async_vector_env_and_subproc_vec_env(env_id):
    check_runs_in_worker_processes(env_id)


def _rss_mb() -> float:
    """The process's resident memory now (not its peak), MB."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


@pytest.mark.parametrize("env_id", SIMULATED_IDS)
def test_300_make_reset_step_close_cycles_leak_no_client_and_little_memory(env_id):
    clients = []

    def cycle(seed):
        env = gym.make(env_id)
        env.reset(seed=seed)
        env.step(env.action_space.sample())
        clients.append(_client(env))
        env.close()

    for seed in range(20):  # warm up: imports, allocator pools
        cycle(seed)
    gc.collect()
    before = _rss_mb()
    for seed in range(300):
        cycle(seed)
    gc.collect()
    growth = _rss_mb() - before
    assert all(pybullet.getConnectionInfo(c)["isConnected"] == 0 for c in clients)
    assert growth < 50.0, f"{growth:.1f} MB"


@pytest.mark.parametrize("env_id", SIMULATED_IDS)
@pytest.mark.parametrize("seed", [0, 7])
def test_the_default_camera_shows_every_pad_and_the_object_at_the_test(env_id, seed):
    """PyBullet's segmentation mask of the default 640 x 480 frame at the test (the optimum's
    plan played to the end): at least 200 pixels of every pad link and of the object (measured
    at seed 2: Preload 858 and 858 of the pads, 30,326 of the box; Regrasp 1,281 to 1,432;
    the former yaw of 15 degrees hid one Preload pad entirely)."""
    from visco_gym.policies import OptimalPolicy

    env = gym.make(env_id, render_mode="rgb_array")
    obs, info = env.reset(seed=seed)
    policy = OptimalPolicy()
    policy.reset(env.unwrapped, obs, info)
    while True:
        obs, _, terminated, truncated, _ = env.step(policy.act(obs))
        if terminated or truncated:
            break
    scene = env.unwrapped.scene
    sim = scene.sim
    frame, mask = sim.render(**scene.view(), segmentation=True)
    assert frame.shape == (480, 640, 3)
    assert sim.pixels_of(mask, sim.bodies["object"]) >= 200
    pads = [sim.pixels_of(mask, scene.gripper.body, link) for link in scene.gripper.pad_links]
    assert min(pads) >= 200, (env_id, pads)
    # the close-up: one pad nearer, larger than any in the default frame
    _, near = sim.render(**scene.view(close_up=True), segmentation=True)
    closer = [sim.pixels_of(near, scene.gripper.body, link) for link in scene.gripper.pad_links]
    assert max(closer) > max(pads), (env_id, closer, pads)
    env.close()


@pytest.mark.parametrize("env_id", ["visco_gym/Preload-v0", "visco_gym/Regrasp-v0"])
def test_the_camera_stays_on_the_objects_start_so_that_the_lift_shows(env_id):
    """The default camera looks where the object stood when the episode's world was built:
    after the lift the object is higher than the camera's target by the lift (3 cm, 2 cm, less
    the sag), and the next episode's world is looked at afresh."""
    env = gym.make(env_id, render_mode="rgb_array")
    held = 0
    for seed in (0, 1):
        env.reset(seed=seed)
        scene = env.unwrapped.scene
        before = np.array(scene.sim.pose("object")[0])  # the grasp closed or not yet
        assert scene.view()["target"] == pytest.approx(tuple(before), abs=1e-4)
        while True:
            *_, terminated, truncated, info = env.step(np.zeros(env.action_space.shape))
            if terminated or truncated:
                break
        target = np.array(scene.view()["target"])
        assert target == pytest.approx(scene.sim.start_position("object"), abs=1e-12)
        assert target == pytest.approx(before, abs=1e-4)  # the new world's box stood there too
        if not info["dropped"]:
            assert scene.sim.pose("object")[0][2] - target[2] > 0.015
            held += 1
    assert held >= 1
    env.close()


@pytest.mark.parametrize("env_id", ["visco_gym/Preload-v0", "visco_gym/Regrasp-v0"])
def test_projected_points_land_on_their_bodies_pixels(env_id):
    """Simulator.project maps world points into the frame of the same camera: the object's
    centre falls on a pixel the segmentation mask gives to the object, and a point 2 cm further
    along +x (the camera's right) lands to its right (the arrows the demo draws use it)."""
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=2)
    env.step(np.zeros(env.action_space.shape, np.float32))
    scene = env.unwrapped.scene
    sim, view = scene.sim, scene.view()
    _, mask = sim.render(**view, segmentation=True)
    centre = np.asarray(sim.pose("object")[0])
    (col, row), (col_right, row_right) = sim.project(
        np.stack([centre, centre + np.array([0.02, 0.0, 0.0])]), **view
    )
    assert mask[round(row), round(col)] == sim.bodies["object"]
    assert col_right > col + 10 and abs(row_right - row) < 0.2 * (col_right - col)
    env.close()
