"""A new task through the documented path only: a task module, a scene module, one record.

:mod:`tests.custom_task.press_task` and :mod:`tests.custom_task.press_scene` define the Press
task (nothing in the package knows it). Registered, it gets its ids and classes, passes the
environment contract, its analytic twin agrees with its simulation, and the command line trains
a PPO agent on it and evaluates that against its reference, with no edit anywhere else.
"""

from __future__ import annotations

import json
import pickle

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import visco_gym
from tests.envs.contract import check_env_without_warnings, check_runs_in_worker_processes
from visco_gym import cli

from . import press_task

ANALYTIC, SIMULATED = press_task.SPEC.analytic_id, press_task.SPEC.simulated_id


def _play(env, seed: int, action) -> tuple:
    obs, _ = env.reset(seed=seed)
    result = env.step(np.asarray(action, dtype=np.float32))
    return obs, result


def test_the_record_registers_its_ids_and_generated_classes():
    assert (ANALYTIC, SIMULATED) == ("visco_test/PressAnalytic-v0", "visco_test/Press-v0")
    assert ANALYTIC in gym.registry and SIMULATED in gym.registry
    assert ANALYTIC in visco_gym.env_ids() and visco_gym.spec_of(SIMULATED) is press_task.SPEC
    assert set(press_task.CLASSES) == {"PressAnalyticEnv", "PressAnalyticVectorEnv", "PressEnv"}
    assert visco_gym.envs.PressEnv is press_task.CLASSES["PressEnv"]
    doc = visco_gym.envs.PressEnv.__doc__
    for section in ("Observation space", "Action space", "Rewards", "Episode end", "Version"):
        assert section in doc
    assert visco_gym.register_task(press_task.SPEC) == press_task.CLASSES  # idempotent
    with pytest.raises(ValueError, match="a task named 'press' is registered already"):
        visco_gym.register_task(press_task.TaskSpec(**{**press_task.SPEC.__dict__, "version": 1}))


@pytest.mark.parametrize("env_id", [ANALYTIC, SIMULATED])
def test_the_environment_contract(env_id):
    check_env_without_warnings(env_id)
    env = gym.make(env_id)
    sb3_check_env(env.unwrapped, warn=False)
    a = _play(env, 3, [0.2])
    b = _play(env, 3, [0.2])
    c = _play(env, 4, [0.2])
    assert np.array_equal(a[0], b[0]) and a[1][1] == b[1][1]  # same seed, same episode
    assert not np.array_equal(a[0], c[0]) and a[1][1] != c[1][1]  # another seed, another
    env.reset(seed=3)
    clone = pickle.loads(pickle.dumps(env.unwrapped))  # mid-episode: the decision still to take
    assert clone.step(np.array([0.2], np.float32))[1] == a[1][1]
    clone.close()
    env.close()


@pytest.mark.parametrize("env_id", [ANALYTIC, SIMULATED])
def test_the_environment_runs_in_worker_processes(env_id):
    check_runs_in_worker_processes(env_id)


def test_the_native_vector_env_equals_the_single_envs():
    vec = gym.make_vec(ANALYTIC, num_envs=6, vectorization_mode="vector_entry_point")
    actions = np.linspace(-1, 1, 6, dtype=np.float32)[:, None]
    obs, _ = vec.reset(seed=10)
    _, rewards, terminated, *_ = vec.step(actions)
    env = gym.make(ANALYTIC)
    for i in range(6):
        single_obs, (_, reward, done, *_) = _play(env, 10 + i, actions[i])
        # numpy's and Python's exp differ in the last bit: the same reward to rounding
        assert np.array_equal(obs[i], single_obs) and done
        assert reward == pytest.approx(rewards[i], rel=1e-12)
    assert terminated.all()


def test_the_analytic_twin_agrees_with_the_simulation_and_the_reference_is_best():
    twin, sim = gym.make(ANALYTIC), gym.make(SIMULATED)
    for seed, action in enumerate((-1.0, -0.6, 0.0, 0.7)):
        info_twin = _play(twin, seed, [action])[1][4]
        info_sim = _play(sim, seed, [action])[1][4]
        for key in ("G1", "G2", "G3"):
            assert info_sim[key] == pytest.approx(info_twin[key], rel=0.01)
        assert info_sim["contact_force"] == pytest.approx(5.0, rel=0.01)
    sim.close()
    obs, info = twin.reset(seed=0)
    best = press_task.optimum(twin.unwrapped.task, info["task"])(obs)
    best_reward = twin.step(best)[1]
    for unit in np.linspace(-1, 1, 41):
        assert _play(twin, 0, [unit])[1][1] <= best_reward + 1e-12


def test_train_with_ppo_and_evaluate_against_the_reference_from_the_command_line(tmp_path):
    config = tmp_path / "ppo_press.yaml"
    config.write_text(
        "algorithm: ppo\n"
        f"env: {ANALYTIC}\n"
        "timesteps: 2\nn_envs: 1\nseeds: [0]\n"
        "hyperparameters: {n_steps: 2, batch_size: 2, n_epochs: 1, gamma: 0.0}\n"
        "evaluation: {every: 2, episodes: 2}\ncheckpoint_every: 2\n"
    )
    out = tmp_path / "runs"
    assert cli.main(["train", "--config", str(config), "--out", str(out), "--quiet"]) == 0
    run = out / "seed_0"
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["timesteps"] == 2
    for env_id in (ANALYTIC, SIMULATED):
        report_dir = tmp_path / env_id.replace("/", "_")
        args = ["evaluate", "--run", str(run), "--episodes", "6", "--out", str(report_dir)]
        assert cli.main([*args, "--env", env_id]) == 0
        report = json.loads((report_dir / "report.json").read_text())
        summary = report["summary"]
        assert set(summary) == {"learned", "random", "no-hold", "longest-hold", "optimum"}
        best = summary["optimum"]["mean_return"]
        assert all(row["mean_return"] <= best + 1e-3 for row in summary.values())
        assert all("hold" in e for e in report["episodes_detail"]["optimum"])


def test_the_config_command_prints_the_new_task_schema(capsys):
    assert cli.main(["config", "press"]) == 0
    assert "max_hold" in capsys.readouterr().out


def test_a_package_declaring_the_entry_point_is_registered_on_import(tmp_path):
    """A distribution with a ``visco_gym.tasks`` entry point: the command line knows its task."""
    import subprocess
    import sys
    from pathlib import Path

    info = tmp_path / "press_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: press-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        "[visco_gym.tasks]\npress = tests.custom_task.press_task\n"
    )
    root = Path(__file__).resolve().parents[2]
    done = subprocess.run(
        [sys.executable, "-m", "visco_gym.cli", "config", "press"],
        capture_output=True,
        text=True,
        cwd=root,
        env={"PYTHONPATH": f"{tmp_path}:{root}", "PATH": ""},
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "max_hold" in done.stdout and done.stderr == ""


def test_the_demo_films_its_simulation_and_names_a_twin_without_frames(tmp_path):
    """A custom task's simulated id is filmed like the built-in ones (640 x 480 camera frames
    from its scene's default camera, the contact panel beside them); its analytic twin has no
    schematic: one clear error naming the id, before any episode."""
    from visco_gym import demo

    summary = demo.run_demo(SIMULATED, tmp_path / "press.gif", seed=1, interval=0.1)
    from PIL import Image

    with Image.open(tmp_path / "press.gif") as gif:
        assert gif.size == (640 + demo.PANEL_WIDTH, 480) and summary["frames"] >= 2
    with pytest.raises(ValueError, match="PressAnalytic-v0' draws no frames: its task record"):
        demo.run_demo(ANALYTIC, tmp_path / "twin.gif", seed=1)
    assert not (tmp_path / "twin.gif").exists()
