"""DAgger of the privileged teacher (agents/imitation.py): what it plays, fits, saves, refuses."""

from __future__ import annotations

import zipfile

import gymnasium as gym
import numpy as np
import pytest
import torch

from agents import config as agent_config
from agents.imitation import DAgger
from agents.train import _model, check, make_vec_env
from visco_gym.wrappers import TeacherLabels

ENV_ID = "visco_gym/TactileRegraspAnalytic-v0"


def _config(**hyperparameters) -> dict:
    return agent_config.load(
        {
            "algorithm": "dagger",
            "env": ENV_ID,
            "n_envs": 2,
            "timesteps": 256,
            "hyperparameters": {
                "n_steps": 64,
                "batch_size": 64,
                "gradient_steps": 50,
                "policy_kwargs": {"net_arch": [32, 32]},
                **hyperparameters,
            },
        }
    )


def _weighted_loss(model: DAgger) -> float:
    """The imitation loss over the whole dataset, computed here from the stored arrays."""
    obs = np.concatenate(model._observations)
    labels, weights = np.concatenate(model._labels), np.concatenate(model._weights)
    with torch.no_grad():
        mean = model.policy.get_distribution(torch.as_tensor(obs)).mode().numpy()
    return float((weights * (mean - labels) ** 2).sum() / weights.sum())


def test_the_first_iteration_plays_the_teacher_and_the_fit_moves_toward_its_labels():
    """Iteration 0 is the teacher's: replaying its labels from the same seeds reproduces every
    stored observation (auto-resets included). The fit after it lowers the imitation loss."""
    cfg = _config(gradient_steps=200)
    venv = make_vec_env(cfg, seed=5)
    model = _model(cfg, venv, 5, None)
    model.learn(total_timesteps=128)  # one iteration: 64 steps x 2 envs
    observations = np.stack(model._observations)  # steps x envs x obs
    labels, weights = np.stack(model._labels), np.stack(model._weights)
    assert observations.shape[:2] == (64, 2) and model.iteration == 1
    for i in range(2):
        env = gym.make(ENV_ID)
        obs, _ = env.reset(seed=5 + i)
        episodes = 0
        for t in range(64):
            np.testing.assert_array_equal(obs, observations[t, i])
            obs, _, terminated, truncated, _ = env.step(labels[t, i])
            if terminated or truncated:
                episodes += 1
                obs, _ = env.reset()
        assert episodes >= 3  # the replay crossed resets
    # weights: corrections only once lifted, never during a move
    lifted = observations[..., 1] > 0
    assert np.all(weights[..., 2:][~lifted] == 0) and np.all(weights[..., 2:][lifted] >= 0)
    untrained = _model(cfg, make_vec_env(cfg, seed=5), 5, None)
    untrained._observations, untrained._labels = model._observations, model._labels
    untrained._weights = model._weights
    assert _weighted_loss(model) < 0.5 * _weighted_loss(untrained)
    venv.close()


def test_later_iterations_play_the_student_and_the_dataset_aggregates():
    """With ``beta`` 0 the second iteration plays the student alone (as fitted after the first):
    replaying the teacher's labels over the first iteration and that student's deterministic
    actions over the second reproduces every stored observation; the dataset keeps both."""
    cfg = _config(beta=0.0)
    model = _model(cfg, make_vec_env(cfg, seed=2), 2, None)
    model.learn(total_timesteps=128)
    fitted = {k: v.clone() for k, v in model.policy.state_dict().items()}
    student = _model(cfg, make_vec_env(cfg, seed=2), 2, None).policy
    student.load_state_dict(fitted)  # the policy that plays iteration 1
    model.learn(total_timesteps=128, reset_num_timesteps=False)
    assert model.iteration == 2 and len(model._observations) == 128
    observations, labels = np.stack(model._observations), np.stack(model._labels)
    differs = 0
    for i in range(2):
        env = gym.make(ENV_ID)
        obs, _ = env.reset(seed=2 + i)
        for t in range(128):
            np.testing.assert_array_equal(obs, observations[t, i])
            if t < 64:
                action = labels[t, i]
            else:
                action = np.clip(student.predict(obs, deterministic=True)[0], -1.0, 1.0)
                differs += bool(np.abs(action - labels[t, i]).max() > 1e-3)
            obs, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                obs, _ = env.reset()
    assert differs > 0  # the student is not the teacher: the replay tells them apart


def test_a_saved_model_holds_the_policy_not_the_dataset(tmp_path):
    cfg = _config(policy_kwargs={"net_arch": [32, 32], "action_groups": [[0, 1], [2, 3]]})
    model = _model(cfg, make_vec_env(cfg, seed=0), 0, None)
    model.learn(total_timesteps=128)
    model.save(tmp_path / "model.zip")
    with zipfile.ZipFile(tmp_path / "model.zip") as archive:
        data = archive.read("data").decode()
    assert "_observations" not in data and "_labels" not in data
    loaded = DAgger.load(tmp_path / "model.zip", device="cpu")
    obs = np.stack(model._observations).reshape(-1, model.observation_space.shape[0])
    np.testing.assert_array_equal(
        loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )
    assert loaded.iteration == model.iteration and loaded.beta == model.beta
    assert loaded.policy.action_groups == [[0, 1], [2, 3]]
    # resumed on a fresh environment (as --resume does): it collects afresh and goes on
    resumed = DAgger.load(tmp_path / "model.zip", env=make_vec_env(cfg, seed=0), device="cpu")
    resumed.learn(total_timesteps=128, reset_num_timesteps=False)
    assert resumed.iteration == model.iteration + 1 and len(resumed._observations) == 64


@pytest.mark.parametrize(
    "config, message",
    [
        (
            {"algorithm": "dagger", "env": "visco_gym/PreloadAnalytic-v0"},
            "config key 'env': algorithm 'dagger' imitates a task's teacher",
        ),
        (
            {"algorithm": "dagger", "env": ENV_ID, "training_reward": "shaped"},
            "config key 'training_reward': algorithm 'dagger' learns from its teacher",
        ),
        (
            {"algorithm": "dagger", "env": ENV_ID, "hyperparameters": {"clip_range": 0.2}},
            "'hyperparameters.clip_range': not an argument of DAgger",
        ),
    ],
)
def test_bad_dagger_config_is_one_clear_message(config, message):
    with pytest.raises(ValueError, match=message):
        agent_config.load(config)


@pytest.mark.parametrize(
    "hyperparameters, message",
    [
        ({"beta": 1.0}, "DAgger beta: must be in \\[0, 1\\), got 1.0"),
        ({"gradient_steps": 0}, "DAgger gradient_steps: must be a positive integer, got 0"),
        ({"final_learning_rate": "low"}, "DAgger final_learning_rate: must be a positive"),
        ({"final_learning_rate": 0.0}, "DAgger final_learning_rate: must be a positive"),
    ],
)
def test_bad_dagger_hyperparameters_stop_before_training(hyperparameters, message):
    with pytest.raises(ValueError, match=f"config key 'hyperparameters': {message}"):
        check(_config(**hyperparameters))


def test_teacher_labels_need_a_task_with_a_teacher():
    with pytest.raises(ValueError, match="algorithm 'dagger' needs an analytic task"):
        TeacherLabels(gym.make("visco_gym/PreloadAnalytic-v0"))


def test_grouped_actor_policy_without_groups_is_sb3_mlp_policy_and_with_them_separates():
    """No ``action_groups``: the parameters of SB3's MlpPolicy, shape for shape. With groups,
    a loss on the correction's entries moves no parameter of the command's network."""
    from stable_baselines3.common.policies import ActorCriticPolicy

    from agents.imitation import GroupedActorPolicy

    env = gym.make(ENV_ID)
    args = (env.observation_space, env.action_space, lambda _: 1e-3)
    plain = GroupedActorPolicy(*args, net_arch=[32, 32])
    sb3 = ActorCriticPolicy(*args, net_arch=[32, 32])
    assert [p.shape for p in plain.parameters()] == [p.shape for p in sb3.parameters()]
    grouped = GroupedActorPolicy(*args, net_arch=[32, 32], action_groups=[[0, 1], [2, 3]])
    obs = torch.as_tensor(np.stack([env.observation_space.sample() for _ in range(16)]))
    mean = grouped.get_distribution(obs).mode()
    assert mean.shape == (16, 4)
    (mean[:, 2:] ** 2).sum().backward()
    command_net, correction_net = grouped.action_net.nets
    assert all(p.grad is None or not p.grad.any() for p in command_net.parameters())
    assert any(p.grad is not None and p.grad.any() for p in correction_net.parameters())
    # the outputs land on their entries: a group [[2, 3], [0, 1]] reorders the heads' outputs
    swapped = GroupedActorPolicy(*args, net_arch=[32, 32], action_groups=[[2, 3], [0, 1]])
    swapped.action_net.nets[0].load_state_dict(correction_net.state_dict())
    swapped.action_net.nets[1].load_state_dict(command_net.state_dict())
    with torch.no_grad():
        torch.testing.assert_close(swapped.action_net(obs), grouped.action_net(obs))


@pytest.mark.parametrize("groups", [[[0, 1], [2]], [[0, 1], [1, 2, 3]], [[0, 1, 2, 3], []]])
def test_bad_action_groups_name_the_key(groups):
    from agents.imitation import GroupedActorPolicy

    env = gym.make(ENV_ID)
    with pytest.raises(ValueError, match="policy_kwargs action_groups: must split"):
        GroupedActorPolicy(
            env.observation_space, env.action_space, lambda _: 1e-3, action_groups=groups
        )


def test_a_seed_reproduces_the_run_and_another_seed_does_not():
    """Same seed, same policy bit for bit (the teacher draws, the minibatches, the init are all
    seeded); another seed, another policy."""

    def trained(seed: int) -> list[np.ndarray]:
        cfg = _config(beta=0.5)
        model = _model(cfg, make_vec_env(cfg, seed=seed), seed, None)
        model.learn(total_timesteps=256)
        return [p.detach().numpy().copy() for p in model.policy.parameters()]

    first, again, other = trained(3), trained(3), trained(4)
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))
    assert not all(np.array_equal(a, b) for a, b in zip(first, other, strict=True))
