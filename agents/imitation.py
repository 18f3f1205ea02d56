"""DAgger with a privileged teacher, on Stable-Baselines3's actor-critic policy.

Why imitation for Tactile Regrasp: the insertion succeeds only when the correction lands within
the fixture's clearance (0.15 mm per axis) of the object's displacement in the hand, out of a
range of +-3 mm, and the displacement to come is read from the creep in readings whose signal is
about 1e-3 of the observation's range. The reward, even shaped, teaches that regression too
coarsely (PPO 0.14-0.2 mm median error, TD3 0.115 mm; docs/results.md), while least squares on
the same observations reaches 0.02 mm (benchmarks/tactile_regrasp_correction.py). A teacher
that knows the true material gives every visited state its label: the student regresses the
teacher's action on its own observations, which is least squares again.

The algorithm (Ross, Gordon & Bagnell 2011, "A reduction of imitation learning and structured
prediction to no-regret online learning", AISTATS): iteration ``i`` plays, in every environment
and at every step, the teacher's action with probability ``beta ** i`` and the student's
deterministic action otherwise; every visited state joins the dataset with the teacher's action
there (:class:`visco_gym.wrappers.TeacherLabels`); the student is then fitted to the whole
dataset by weighted least squares (each action entry's squared error over the labels' variance
of that entry, times the teacher's weight of it: a correction is imitated only where it
matters). Iteration 0 is pure teacher, so the first fit is behaviour cloning; later ones are
on the student's own state distribution, which is what makes the learned policy recover from
its own mistakes.

Why not a library: the ``imitation`` package (HumanCompatibleAI) has DAgger, but its trainer
asks for an expert *policy* over observations, while the privileged teacher acts on the hidden
state, and it would add a dependency for ~100 lines. :class:`DAgger` subclasses SB3's PPO so
that everything else is SB3's: the policy class, VecNormalize, callbacks (evaluation,
checkpoints, progress bar), saving and loading; PPO's own update is not used.
"""

from __future__ import annotations

from functools import partial

import numpy as np
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.utils import LinearSchedule
from stable_baselines3.common.vec_env import VecEnvWrapper
from torch import nn


class _GroupedHeads(nn.Module):
    """One MLP per group of action entries, from the same features; outputs in entry order."""

    def __init__(self, features: int, widths, activation, groups, ortho: bool):
        super().__init__()
        self.nets = nn.ModuleList()
        for group in groups:
            net = nn.Sequential(*create_mlp(features, len(group), list(widths), activation))
            if ortho:  # SB3's initialization: sqrt(2) for hidden layers, 0.01 for the output
                net.apply(partial(ActorCriticPolicy.init_weights, gain=np.sqrt(2)))
                ActorCriticPolicy.init_weights(net[-1], gain=0.01)
            self.nets.append(net)
        order = [entry for group in groups for entry in group]
        self.register_buffer("inverse", th.as_tensor(np.argsort(order)), persistent=False)

    def forward(self, features: th.Tensor) -> th.Tensor:
        return th.cat([net(features) for net in self.nets], dim=-1)[..., self.inverse]


class GroupedActorPolicy(ActorCriticPolicy):
    """SB3's actor-critic MLP policy; with ``action_groups``, one actor network per group.

    Without ``action_groups`` this is SB3's ``MlpPolicy`` exactly. With it (a partition of the
    action's entries, for example ``[[0, 1], [2, 3]]``), each group has its own MLP of the
    actor's ``net_arch`` widths from the features to its entries. Why: imitating Tactile
    Regrasp's teacher, the correction is a regression to ~0.02 mm out of +-3 mm, while the
    command's label is a decision the observations cannot always predict (it depends on the
    hidden material); sharing hidden units, the command's irreducible error drowns the
    correction's (measured on 150k labelled states, 200 epochs: 81 % of held-out corrections
    within 0.05 mm of the label shared, 91 % with a network of their own; docs/envs.md).
    """

    def __init__(self, *args, action_groups=None, **kwargs):
        self.action_groups = (
            None if action_groups is None else [[int(e) for e in g] for g in action_groups]
        )
        super().__init__(*args, **kwargs)

    def _get_constructor_parameters(self) -> dict:
        return {**super()._get_constructor_parameters(), "action_groups": self.action_groups}

    def _build(self, lr_schedule) -> None:
        super()._build(lr_schedule)
        if self.action_groups is None:
            return
        action_dim = int(np.prod(self.action_space.shape))
        entries = sorted(e for g in self.action_groups for e in g)
        if entries != list(range(action_dim)) or not all(self.action_groups):
            raise ValueError(
                "policy_kwargs action_groups: must split the action's entries "
                f"0..{action_dim - 1} into non-empty groups, each entry once, "
                f"got {self.action_groups!r}"
            )
        widths = self.net_arch["pi"] if isinstance(self.net_arch, dict) else self.net_arch
        self.mlp_extractor.policy_net = nn.Identity()  # the actor's latent is the features
        self.action_net = _GroupedHeads(
            self.features_dim,
            widths,
            self.activation_fn,
            self.action_groups,
            self.ortho_init,
        )
        self.optimizer = self.optimizer_class(
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )


class DAgger(PPO):
    """DAgger of a privileged teacher's labels into an SB3 ``MlpPolicy`` (the actor's mean).

    Parameters
    ----------
    policy, env
        As for :class:`stable_baselines3.PPO`; ``env`` must put the teacher's labels in its
        infos (:class:`visco_gym.wrappers.TeacherLabels`, added by the training runner).
    learning_rate : float or schedule
        Adam's step size of the fit.
    final_learning_rate : float or None
        If given, the step size falls linearly from ``learning_rate`` to it over the training
        (SB3's ``LinearSchedule``): a regression as fine as the insertion's needs the step's
        noise to fall at the end.
    n_steps : int
        Steps per environment collected per iteration.
    batch_size : int
        Samples per gradient step.
    gradient_steps : int
        Gradient steps of the fit after each iteration's collection (minibatches drawn
        uniformly from the whole dataset).
    beta : float
        In [0, 1): iteration ``i`` plays the teacher with probability ``beta ** i``.
    policy_kwargs, tensorboard_log, verbose, seed, device
        As for :class:`stable_baselines3.PPO`.

    Notes
    -----
    The dataset lives in memory and is not part of a checkpoint: a resumed run continues with
    the checkpoint's policy and iteration count (so ``beta``'s decay), collecting afresh.
    """

    policy_aliases = {"MlpPolicy": GroupedActorPolicy}  # SB3's MlpPolicy unless grouped

    def __init__(
        self,
        policy,
        env,
        learning_rate=1e-3,
        n_steps: int = 512,
        batch_size: int = 256,
        gradient_steps: int = 300,
        beta: float = 0.7,
        final_learning_rate: float | None = None,
        policy_kwargs: dict | None = None,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: str = "auto",
        _init_setup_model: bool = True,
    ):
        if isinstance(beta, bool) or not 0.0 <= beta < 1.0:
            raise ValueError(f"DAgger beta: must be in [0, 1), got {beta!r}")
        if int(gradient_steps) != gradient_steps or gradient_steps < 1:
            raise ValueError(
                f"DAgger gradient_steps: must be a positive integer, got {gradient_steps!r}"
            )
        if final_learning_rate is not None:
            number = isinstance(final_learning_rate, int | float)
            if isinstance(final_learning_rate, bool) or not (number and final_learning_rate > 0):
                raise ValueError(
                    f"DAgger final_learning_rate: must be a positive number, "
                    f"got {final_learning_rate!r}"
                )
            learning_rate = LinearSchedule(float(learning_rate), float(final_learning_rate), 1.0)
        self.beta = float(beta)
        self.gradient_steps = int(gradient_steps)
        self.iteration = 0
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            n_steps=n_steps,
            batch_size=batch_size,
            n_epochs=1,
            policy_kwargs=policy_kwargs,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            seed=seed,
            device=device,
            _init_setup_model=_init_setup_model,
        )
        self._clear_dataset()

    def _clear_dataset(self) -> None:
        self._observations: list[np.ndarray] = []  # raw (unnormalized) observations
        self._labels: list[np.ndarray] = []
        self._weights: list[np.ndarray] = []
        self._next_labels = None  # the teacher's labels of the current observations

    def _excluded_save_params(self) -> list[str]:
        return [
            *super()._excluded_save_params(),
            "_observations",
            "_labels",
            "_weights",
            "_next_labels",
        ]

    def _setup_learn(self, total_timesteps, callback=None, reset_num_timesteps=True, *args, **kw):
        resets = reset_num_timesteps or self._last_obs is None  # SB3 resets the env then
        out = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, *args, **kw)
        if resets:  # the labels held were of the observations before the reset
            self._next_labels = None
        return out

    def _base_vec_env(self):
        env = self.env
        return env.unwrapped if isinstance(env, VecEnvWrapper) else env

    @staticmethod
    def _labels_of(infos) -> tuple[np.ndarray, np.ndarray]:
        try:
            action = np.stack([info["teacher_action"] for info in infos])
            weight = np.stack([info["teacher_weight"] for info in infos])
        except KeyError:
            raise ValueError(
                "DAgger: the environment gives no teacher labels (info['teacher_action']); "
                "wrap it in visco_gym.wrappers.TeacherLabels"
            ) from None
        return action.astype(np.float32), weight.astype(np.float32)

    def _raw_observations(self) -> np.ndarray:
        vec_normalize = self.get_vec_normalize_env()
        raw = self._last_obs if vec_normalize is None else vec_normalize.get_original_obs()
        return np.array(raw, dtype=np.float32)

    def collect_rollouts(self, env, callback, rollout_buffer, n_rollout_steps: int) -> bool:
        """Play the teacher/student mixture for ``n_rollout_steps``; aggregate the labels."""
        assert self._last_obs is not None, "No previous observation was provided"
        self.policy.set_training_mode(False)
        base = self._base_vec_env()
        if self._next_labels is None:  # first call since the reset of _setup_learn
            self._next_labels = self._labels_of(base.reset_infos)
        rng = np.random.default_rng([self.seed or 0, self.iteration])
        teacher_share = self.beta**self.iteration
        callback.on_rollout_start()
        for _ in range(n_rollout_steps):
            labels, weights = self._next_labels
            self._observations.append(self._raw_observations())
            self._labels.append(labels)
            self._weights.append(weights)
            with th.no_grad():
                student = self.policy.predict(self._last_obs, deterministic=True)[0]
            teacher = rng.random(env.num_envs) < teacher_share
            actions = np.where(teacher[:, None], labels, student)
            actions = np.clip(actions, self.action_space.low, self.action_space.high)
            new_obs, rewards, dones, infos = env.step(actions)
            self.num_timesteps += env.num_envs
            callback.update_locals(locals())
            if not callback.on_step():
                return False
            self._update_info_buffer(infos, dones)
            # a finished episode's environment was reset: its labels are the reset's
            next_infos = [
                base.reset_infos[i] if done else info
                for i, (done, info) in enumerate(zip(dones, infos, strict=True))
            ]
            self._next_labels = self._labels_of(next_infos)
            self._last_obs = new_obs
            self._last_episode_starts = dones
        callback.update_locals(locals())
        callback.on_rollout_end()
        return True

    def train(self) -> None:
        """Fit the actor's mean to the dataset by weighted least squares."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        raw = np.concatenate(self._observations)
        vec_normalize = self.get_vec_normalize_env()
        observations = raw if vec_normalize is None else vec_normalize.normalize_obs(raw)
        labels = np.concatenate(self._labels)
        weights = np.concatenate(self._weights)
        # each entry's errors in units of its labels' spread (a correction's spread is
        # ~0.2 of the unit range, a command's ~1): every entry counts alike
        counted = weights.sum(0)
        mean = (weights * labels).sum(0) / np.maximum(counted, 1.0)
        variance = (weights * (labels - mean) ** 2).sum(0) / np.maximum(counted, 1.0)
        scale = th.as_tensor(1.0 / np.maximum(variance, 1e-6), dtype=th.float32)
        obs_t = th.as_tensor(observations, dtype=th.float32)
        labels_t, weights_t = th.as_tensor(labels), th.as_tensor(weights)
        generator = th.Generator().manual_seed(int(self.seed or 0) * 100_003 + self.iteration)
        losses = []
        for _ in range(self.gradient_steps):
            batch = th.randint(len(obs_t), (self.batch_size,), generator=generator)
            mean_action = self.policy.get_distribution(obs_t[batch]).mode()
            squared = (mean_action - labels_t[batch]) ** 2 * scale * weights_t[batch]
            loss = squared.sum() / th.clamp(weights_t[batch].sum(), min=1.0)
            self.policy.optimizer.zero_grad()
            loss.backward()
            self.policy.optimizer.step()
            losses.append(loss.item())
        self.iteration += 1
        self._n_updates += self.gradient_steps
        self.logger.record("train/imitation_loss", float(np.mean(losses)))
        self.logger.record("train/teacher_share", self.beta ** (self.iteration - 1))
        self.logger.record("train/dataset", len(obs_t))
        self.logger.record("train/n_updates", self._n_updates)
