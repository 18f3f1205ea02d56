"""Training smoke tests, config errors, interruption and resume, the evaluation report."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3.common.callbacks import BaseCallback

from agents import config as agent_config
from agents.evaluate import evaluate
from agents.train import MODEL, NORMALIZATION, check, latest_checkpoint, load_run, train
from visco_gym import cli

pytestmark = pytest.mark.heavy(255)  # seconds under -n 2: run first (tests/conftest.py)

CONFIGS = Path(__file__).parents[2] / "configs" / "agents"
SMOKE = {
    "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 2, "gamma": 0.0},
    "sac": {"learning_starts": 200, "batch_size": 64, "gamma": 0.0},
    "td3": {"learning_starts": 200, "batch_size": 64, "gamma": 0.0},
    "recurrent_ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 2, "gamma": 0.0},
}


def _config(algorithm="ppo", env="visco_gym/PreloadAnalytic-v0", **overrides) -> dict:
    base = {
        "algorithm": algorithm,
        "env": env,
        "timesteps": 2000,
        "seeds": [0],
        "n_envs": 4,
        "hyperparameters": SMOKE[algorithm],
        "evaluation": {"every": 1000, "episodes": 5},
        "checkpoint_every": 500,
    }
    base.update(overrides)
    return agent_config.load(base)


@pytest.mark.parametrize("algorithm", ["ppo", "sac", "td3", "recurrent_ppo"])
@pytest.mark.parametrize("env", ["visco_gym/PreloadAnalytic-v0", "visco_gym/RegraspAnalytic-v0"])
def test_every_algorithm_trains_on_both_tasks(tmp_path, algorithm, env):
    cfg = _config(algorithm, env, normalize={"observation": True, "reward": False})
    metrics = train(cfg, tmp_path, 0, progress_bar=False)
    run = tmp_path / "seed_0"
    assert metrics["timesteps"] >= 2000 and (run / MODEL).is_file()
    assert (run / NORMALIZATION).is_file() and (run / "config.yaml").is_file()
    assert json.loads((run / "metrics.json").read_text())["evaluations"]  # periodic evaluation
    assert any((run / "tb").rglob("events.out.tfevents.*"))  # TensorBoard
    model, loaded_cfg, normalization = load_run(run)
    assert loaded_cfg["algorithm"] == algorithm and normalization is not None
    obs = np.zeros(model.observation_space.shape, dtype=np.float32)
    action, _ = model.predict(obs, deterministic=True)
    assert np.all(np.abs(action) <= 1.0 + 1e-6)


@pytest.mark.parametrize(
    "config, message",
    [
        ({"algorithm": "dqn"}, "config key 'algorithm': must be one of"),
        ({"colour": 1}, "unknown config key 'colour'"),
        ({"timesteps": "many"}, "config key 'timesteps': expected an integer"),
        ({"hyperparameters": {"learning_rat": 0.1}}, "'hyperparameters.learning_rat': not an"),
        ({"hyperparameters": {"n_steps": "64"}}, "'hyperparameters.n_steps': expected a number"),
        ({"seeds": []}, "config key 'seeds': expected a list of integers"),
        ({"env": "visco_gym/Nope-v0"}, "config key 'env': must be one of"),
        ({"hyperparameters": {"learning_rate": "lin_"}}, "expected a number or lin_<start>"),
        ({"hyperparameters": {"learning_rate": "lin_-1e-3"}}, "got 'lin_-1e-3'"),
        ({"hyperparameters": {"clip_range": "lin_nan"}}, "'hyperparameters.clip_range'"),
        ({"hyperparameters": {"learning_rate": "cos_1e-3"}}, "got 'cos_1e-3'"),
        ({"hyperparameters": {"n_steps": "lin_64"}}, "'hyperparameters.n_steps': expected a"),
    ],
)
def test_bad_config_is_one_clear_message(config, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        agent_config.load(config)


def test_a_linear_schedule_falls_from_its_start_to_zero_over_the_training(tmp_path):
    """`learning_rate: lin_2e-3` (rl-baselines3-zoo's notation): the optimizer's rate starts at
    2e-3, and each update uses 2e-3 times the share of the steps left after its rollout."""
    rates = []

    class Rates(BaseCallback):
        def _on_rollout_start(self) -> None:  # after each update: the rate it used
            rates.append(self.model.policy.optimizer.param_groups[0]["lr"])

        def _on_step(self) -> bool:
            return True

    cfg = _config(
        "ppo",
        timesteps=1024,
        hyperparameters={**SMOKE["ppo"], "learning_rate": "lin_2e-3", "n_steps": 64},
    )
    train(cfg, tmp_path, 0, progress_bar=False, extra_callbacks=[Rates()])
    # 4 environments x 64 steps: updates after 256, 512, 768 (and 1024) steps, each with the
    # rate of the share left, 1 - 256 k / 1024
    assert rates == pytest.approx([2e-3 * (1 - k / 4) for k in (0, 1, 2, 3)], rel=1e-9)
    saved = yaml.safe_load((tmp_path / "seed_0" / "config.yaml").read_text())
    assert saved["hyperparameters"]["learning_rate"] == "lin_2e-3"  # as written


def test_bad_env_config_and_missing_file_stop_before_training(tmp_path, capsys):
    with pytest.raises(ValueError, match="config key 'env_config': unknown config key 'mass'"):
        check(_config(env_config={"mass": 1.0}))
    with pytest.raises(ValueError, match="config key 'hyperparameters'"):
        check(_config(hyperparameters={"batch_size": 0}))
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["train", "--config", str(tmp_path / "missing.yaml")])
    assert exit_info.value.code == 2
    assert "agent config file not found" in capsys.readouterr().err
    for seed in ("-1", str(2**31)):  # --seed as the config's seeds (a traceback before)
        with pytest.raises(SystemExit) as exit_info:
            cli.main(["train", "--config", str(CONFIGS / "ppo_preload.yaml"), "--seed", seed])
        assert exit_info.value.code == 2
        message = f"argument --seed: must be an integer in [0, 2,147,483,647], got {seed}"
        assert message in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()  # nothing was trained


@pytest.mark.parametrize(
    "noise, message",
    [
        ({"sigma": -0.1}, "'hyperparameters.action_noise.sigma': must be finite and >= 0"),
        ({"sigma": [0.1, 0.2]}, "'hyperparameters.action_noise.sigma': expected a number"),
        ({"sigma": "big"}, "'hyperparameters.action_noise.sigma': expected a number"),
        ({"scale": 0.1}, "'hyperparameters.action_noise': expected {sigma"),
    ],
)
def test_bad_action_noise_is_one_clear_message(noise, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        check(_config("td3", hyperparameters={**SMOKE["td3"], "action_noise": noise}))


def test_action_noise_is_gaussian_with_the_configured_sigma_per_entry():
    """``action_noise: {sigma: [...]}`` becomes SB3's NormalActionNoise, one sigma per action
    entry (Preload's three), and a number is broadcast; the sample spread shows it."""
    from agents.train import action_noise

    space = gym.make("visco_gym/PreloadAnalytic-v0").action_space
    noise = action_noise({"sigma": [0.3, 0.02, 0.0]}, space)
    draws = np.array([noise() for _ in range(4000)])
    assert draws.shape == (4000, 3)
    np.testing.assert_allclose(draws.std(axis=0)[:2], [0.3, 0.02], rtol=0.05)
    assert np.all(draws[:, 2] == 0.0)
    np.testing.assert_allclose(draws.mean(axis=0), 0.0, atol=0.02)
    np.testing.assert_array_equal(action_noise({"sigma": 0.1}, space)._sigma, [0.1] * 3)


class _Interrupt(BaseCallback):
    def __init__(self, at: int):
        super().__init__()
        self.at = at

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.at:
            raise KeyboardInterrupt
        return True


def test_interrupted_run_resumes_with_its_steps_statistics_and_logs(tmp_path):
    cfg = _config("ppo", normalize={"observation": True, "reward": False}, timesteps=3000)
    with pytest.raises(KeyboardInterrupt):
        train(cfg, tmp_path, 0, progress_bar=False, extra_callbacks=[_Interrupt(1500)])
    run = tmp_path / "seed_0"
    steps, _ = latest_checkpoint(run)
    assert 1500 <= steps < 3000 and not (run / MODEL).exists()
    stats_file = run / "checkpoints" / f"model_vecnormalize_{steps}_steps.pkl"
    import pickle

    count_at_checkpoint = pickle.loads(stats_file.read_bytes()).obs_rms.count
    with pytest.raises(ValueError, match="already holds a run; use --resume"):
        train(cfg, tmp_path, 0, progress_bar=False)
    metrics = train(cfg, tmp_path, 0, resume=True, progress_bar=False)
    assert metrics["timesteps"] >= 3000  # counted from the checkpoint, not from zero
    _, _, normalization = load_run(run)
    assert normalization.obs_rms.count > count_at_checkpoint  # the statistics carried on
    event_dirs = {p.parent for p in (run / "tb").rglob("events.out.tfevents.*")}
    assert len(event_dirs) == 1  # one TensorBoard run, continued
    curve = [e["timesteps"] for e in metrics["evaluations"]]
    assert curve == sorted(curve) and curve[-1] > steps


def test_evaluation_report(tmp_path):
    train(_config("ppo", timesteps=1000), tmp_path, 0, progress_bar=False)
    report = evaluate(tmp_path / "seed_0", episodes=6, out=tmp_path / "report")
    summary = report["summary"]
    assert set(summary) == {
        "learned",
        "random",
        "no-preload",
        "longest-preload",
        "greedy",
        "optimum",
    }
    # the summary's numbers recomputed from the episodes it reports, by hand
    from scipy import stats

    detail = json.loads((tmp_path / "report" / "report.json").read_text())["episodes_detail"]
    optimum = np.mean([e["return"] for e in detail["optimum"]])
    for name, row in summary.items():
        returns = np.array([e["return"] for e in detail[name]])
        assert len(returns) == 6 and [e["seed"] for e in detail[name]] == list(
            range(2_000_000, 2_000_006)
        )
        assert row["mean_return"] == pytest.approx(returns.mean(), rel=1e-12)
        half = stats.t.ppf(0.975, 5) * returns.std(ddof=1) / np.sqrt(6)
        assert row["ci95"] == pytest.approx(half, rel=1e-9)
        assert row["gap"] == pytest.approx((optimum - returns.mean()) / abs(optimum), abs=1e-12)
        assert row["survival_rate"] == np.mean([e["survived"] for e in detail[name]])
    # the same tasks for every policy: the optimum's preload is the analytic optimum's
    from visco_gym.optimum import optimal_preload
    from visco_gym.tasks.preload import PreloadTask

    env = gym.make("visco_gym/PreloadAnalytic-v0")
    _, info = env.reset(seed=2_000_000)
    best = optimal_preload(PreloadTask(), info["task"])
    # (the environment takes the action as float32: 1e-6 of the range)
    assert detail["optimum"][0]["preload"] == pytest.approx(best.physical["preload"], abs=1e-5)
    for name in ("report.md", "report.json", "returns.png", "actions.png"):
        assert (tmp_path / "report" / name).stat().st_size > 0
    assert "| optimum |" in (tmp_path / "report" / "report.md").read_text()


def _wrappers(venv) -> list[type]:
    env, chain = venv.envs[0], []
    while hasattr(env, "env"):
        chain.append(type(env))
        env = env.env
    return chain


def test_training_on_the_expected_survival_runs_and_evaluates_on_the_real_reward(
    tmp_path, monkeypatch
):
    from agents import train as train_module
    from agents.wrappers import ExpectedSurvival

    made = []  # every vector env train() builds: (training flag, its wrappers)
    build = train_module.make_vec_env

    def spy(cfg, seed, n_envs=None, training=True):
        venv = build(cfg, seed, n_envs, training)
        made.append((training, _wrappers(venv)))
        return venv

    monkeypatch.setattr(train_module, "make_vec_env", spy)
    cfg = _config("ppo", "visco_gym/RegraspAnalytic-v0", training_reward="expected")
    metrics = train(cfg, tmp_path, 0, progress_bar=False)
    assert metrics["timesteps"] >= 2000 and metrics["evaluations"]
    assert [training for training, _ in made] == [True, False]  # the training, the evaluation env
    assert ExpectedSurvival in made[0][1]  # trained on the expectation
    assert ExpectedSurvival not in made[1][1]  # evaluated on the environment's own reward
    with pytest.raises(ValueError, match="config key 'training_reward': 'expected' needs env"):
        _config("ppo", training_reward="expected")  # Preload: not offered


def test_learning_happens_ppo_beats_random_on_preload(tmp_path):
    """A short PPO run on the default Preload task beats random actions by a wide margin."""
    cfg = _config(
        "ppo",
        timesteps=16_384,
        n_envs=8,
        hyperparameters={
            "n_steps": 256,
            "batch_size": 256,
            "n_epochs": 10,
            "gamma": 0.0,
            "gae_lambda": 0.0,
            "learning_rate": 1e-3,
        },
        evaluation={"every": 100_000, "episodes": 5},
        checkpoint_every=100_000,
    )
    train(cfg, tmp_path, 0, progress_bar=False)
    from agents.evaluate import paired_margin, play
    from agents.policies import LearnedPolicy, RandomPolicy

    model, _, normalization = load_run(tmp_path / "seed_0")
    env = gym.make("visco_gym/PreloadAnalytic-v0")
    seeds = range(2_000_000, 2_000_100)  # held out
    results = {
        "learned": play(env, LearnedPolicy(model, normalization), seeds),
        "random": play(env, RandomPolicy(0), seeds),
    }
    mean, half = paired_margin(results, "learned", "random")
    assert mean - half > 0.25, (mean, half)  # measured: +0.49 +- 0.12 (random 0.77, PPO 1.25)


def test_touch_recovered_is_the_share_of_the_value_of_touch():
    """Synthetic returns: a policy exactly 60 % of the way from blind to clairvoyant on every
    task recovers 60 % with a zero-width interval; noise around it gives an interval that holds
    the ratio of the means, computed by hand."""
    from agents.evaluate import touch_recovered

    rng = np.random.default_rng(1)
    blind = rng.uniform(0.2, 0.6, 200)
    clair = blind + rng.uniform(0.1, 0.5, 200)

    def episodes(values):
        return [{"return": float(v)} for v in values]

    exact = {
        "learned": episodes(blind + 0.6 * (clair - blind)),
        "blind": episodes(blind),
        "optimum": episodes(clair),
    }
    t = touch_recovered(exact)["return"]
    assert t["fraction"] == pytest.approx(0.6, abs=1e-12)
    assert t["ci95"] == pytest.approx([0.6, 0.6], abs=1e-12)
    noisy = dict(exact, learned=episodes(blind + 0.6 * (clair - blind) + rng.normal(0, 0.3, 200)))
    t = touch_recovered(noisy)["return"]
    learned = np.array([e["return"] for e in noisy["learned"]])
    by_hand = (learned.mean() - blind.mean()) / (clair.mean() - blind.mean())
    assert t["fraction"] == pytest.approx(by_hand, rel=1e-12)
    low, high = t["ci95"]
    assert low < by_hand < high and 0.05 < high - low < 1.0


def test_evaluation_of_a_tactile_task_reports_the_value_of_touch_recovered(tmp_path):
    cfg = _config(
        "ppo", "visco_gym/TactilePreloadAnalytic-v0", timesteps=1000, training_reward="expected"
    )
    train(cfg, tmp_path, 0, progress_bar=False)
    report = evaluate(tmp_path / "seed_0", episodes=6, out=tmp_path / "report")
    assert {"learned", "optimum", "blind", "estimate-then-act"} <= set(report["summary"])
    detail = json.loads((tmp_path / "report" / "report.json").read_text())["episodes_detail"]
    for label, key in (("return", "return"), ("expected", "expected_return")):
        r, b, c = (np.mean([e[key] for e in detail[n]]) for n in ("learned", "blind", "optimum"))
        t = report["touch_recovered"][label]
        assert t["fraction"] == pytest.approx((r - b) / (c - b), rel=1e-9)
        assert t["ci95"][0] <= t["ci95"][1]
    assert "Value of touch recovered" in (tmp_path / "report" / "report.md").read_text()


TACTILE_CONFIGS = sorted(
    p for p in (Path(__file__).parents[2] / "configs" / "agents").glob("*tactile*.yaml")
)


@pytest.mark.parametrize("path", TACTILE_CONFIGS, ids=lambda p: p.stem)
def test_the_tactile_agent_configs_train_one_rollout_and_evaluate(tmp_path, path):
    """Each shipped tactile config as written (its algorithm, policy, hyperparameters and
    training reward), for one rollout (an off-policy config: a few updates after a short
    warm-up): it trains, saves, and its policy plays the task."""
    cfg = agent_config.load(path)
    hyperparameters = cfg["hyperparameters"]
    if "n_steps" in hyperparameters:  # on-policy: one rollout
        steps = hyperparameters["n_steps"] * cfg["n_envs"]
    else:  # off-policy: a few updates after a short warm-up (the config's own is long)
        steps = 40 * cfg["n_envs"]
        hyperparameters = {**hyperparameters, "learning_starts": 20 * cfg["n_envs"]}
    cfg = agent_config.load(
        path,
        timesteps=steps,
        seeds=[0],
        evaluation={"every": steps, "episodes": 2},
        hyperparameters=hyperparameters,
    )
    metrics = train(cfg, tmp_path, 0, progress_bar=False)
    assert metrics["timesteps"] >= steps and metrics["evaluations"]
    model, _, normalization = load_run(tmp_path / "seed_0")
    from agents.evaluate import play
    from agents.policies import LearnedPolicy

    episodes = play(gym.make(cfg["env"]), LearnedPolicy(model, normalization), range(3))
    assert len(episodes) == 3 and all(np.isfinite(e["return"]) for e in episodes)


def test_baselines_played_by_workers_are_the_serial_ones():
    """`--workers`: the baselines' episodes (returns, actions, every kept key) do not depend on
    how many processes share the tasks, random's one action stream included."""
    from agents.evaluate import play_baselines

    env_id, seeds = "visco_gym/TactilePreloadAnalytic-v0", range(2_000_000, 2_000_005)
    serial = play_baselines(env_id, {}, seeds, workers=1)
    shared = play_baselines(env_id, {}, seeds, workers=2)
    assert list(shared) == list(serial)  # the same policies, in the same order
    assert {"random", "optimum", "blind", "estimate-then-act"} <= set(serial)
    assert shared == serial
    with pytest.raises(ValueError, match="--workers must be a positive integer, got 0"):
        play_baselines(env_id, {}, seeds, workers=0)


def test_an_evaluation_over_ray_workers_reports_what_the_serial_one_does(tmp_path):
    """`visco-gym evaluate --workers 2`: every policy's tasks (the learned one's too, its
    model shipped to the workers as bytes) over Ray, in PyBullet with full stepping; the report
    (JSON with every episode, Markdown) is the serial one, byte for byte."""
    fully_stepped = {"timing": {"fast_forward": False}}
    cfg = _config("ppo", timesteps=256, env_config=fully_stepped, normalize={"observation": True})
    train(cfg, tmp_path, 0, progress_bar=False)
    run = tmp_path / "seed_0"
    reports = {}
    for workers in (1, 2):
        out = tmp_path / f"report_{workers}"
        evaluate(run, "visco_gym/Preload-v0", episodes=4, out=out, workers=workers)
        reports[workers] = [(out / name).read_bytes() for name in ("report.json", "report.md")]
    assert reports[2] == reports[1]
    detail = json.loads(reports[1][0])["episodes_detail"]
    assert next(iter(detail)) == "learned" and len(detail["learned"]) == 4
    assert {"random", "optimum"} <= set(detail)


def test_sequential_play_meets_the_tasks_of_the_training_evaluation():
    """The learning curves' reference lines play the tasks the training's evaluation env
    meets: one environment seeded once, then its episodes in turn (SB3 autoresets unseeded)."""
    from agents.train import make_vec_env
    from visco_gym.evaluation import play
    from visco_gym.policies import Policy

    class Recorder(Policy):
        name = "recorder"

        def __init__(self):
            self.tasks = []

        def reset(self, env, obs, info):
            super().reset(env, obs, info)
            self.tasks.append(dict(info["task"]))

        def act(self, obs):
            return np.zeros(self.task.action_space.shape, dtype=np.float32)

    cfg = _config("ppo", "visco_gym/TactilePreloadAnalytic-v0")
    recorder = Recorder()
    play(gym.make(cfg["env"]), recorder, range(1_000_000, 1_000_004), sequential=True)
    venv = make_vec_env(cfg, 1_000_000, n_envs=1, training=False)
    venv.seed(1_000_000)
    venv.reset()
    seen = [dict(venv.envs[0].unwrapped.params)]
    while len(seen) < 4:
        _, _, done, _ = venv.step(np.zeros((1, 5), dtype=np.float32))
        if done[0]:
            seen.append(dict(venv.envs[0].unwrapped.params))
    assert seen == recorder.tasks
    assert len({t["mass"] for t in seen}) == 4  # four different tasks
