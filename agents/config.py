"""Agent configurations: what to train, how, for how long, with which seeds.

A config is a YAML file (``configs/agents/*.yaml``) validated against :data:`SCHEMA` by the
same machinery as the task configs (:mod:`visco_gym.tasks.config`): an unknown key, a wrong
type or a missing file is a ``ValueError`` naming the key or path. :func:`check` then builds
everything training needs, without training: the environment with its ``env_config`` and the
SB3 model with its ``hyperparameters``, so a bad config stops before the first step.
"""

from __future__ import annotations

import inspect
import math
from pathlib import Path

import visco_gym
from visco_gym.registration import TASKS, spec_of
from visco_gym.tasks.config import Param, load_mapping, resolve, to_yaml

ALGORITHMS = ("ppo", "sac", "td3", "recurrent_ppo", "dagger")
# The policy class each algorithm takes: RecurrentPPO (sb3-contrib) an LSTM over the
# observations, which remembers readings older than a task's reading history.
POLICIES = {
    "ppo": "MlpPolicy",
    "sac": "MlpPolicy",
    "td3": "MlpPolicy",
    "recurrent_ppo": "MlpLstmPolicy",
    "dagger": "MlpPolicy",  # SB3's actor-critic policy, its actor fitted (agents/imitation.py)
}
ENV_IDS = tuple(sorted(visco_gym.env_ids()))  # the built-in tasks' ids (any registered id works)

SCHEMA = {
    "algorithm": Param(
        "str",
        "ppo",
        "Stable-Baselines3 algorithm, or 'dagger': imitation of the task's privileged teacher "
        "(agents/imitation.py)",
        choices=ALGORITHMS,
    ),
    "env": Param("str", "visco_gym/PreloadAnalytic-v0", "environment id (a registered task's)"),
    "env_config": Param(
        "mapping", {}, "overrides of the task config (keys of configs/envs/<task>.yaml)"
    ),
    "timesteps": Param("int", 200_000, "environment steps to train", "", 1, 1e10),
    "seeds": Param("ints", [0, 1, 2], "training seeds (one run each)", "", 0, 2**31 - 1),
    "n_envs": Param("int", 8, "parallel environments per vector env", "", 1, 1024),
    "vec_env": Param(
        "str",
        "dummy",
        "vector env class: SB3's DummyVecEnv or SubprocVecEnv of single environments, or "
        "'native', the task's own numpy-batched vector environment (analytic twins; "
        "agents/vec_env.py)",
        choices=("dummy", "subproc", "native"),
    ),
    "normalize": {
        "observation": Param("bool", False, "VecNormalize the observations"),
        "reward": Param("bool", False, "VecNormalize the rewards"),
    },
    "policy": Param(
        "str",
        "auto",
        "SB3 policy class ('auto': MlpPolicy, MlpLstmPolicy for recurrent_ppo)",
        choices=("auto", "MlpPolicy", "MlpLstmPolicy"),
    ),
    "training_reward": Param(
        "str",
        "realized",
        "reward trained on: the environment's ('realized'), or one its task's record offers "
        "(Regrasp and the tactile tasks: 'expected', the outcome's draw replaced by its "
        "expectation; Tactile Regrasp also 'shaped', that less 1 per mm of correction error)",
    ),
    "hyperparameters": Param(
        "mapping",
        {},
        "keyword arguments of the SB3 algorithm (learning_rate, clip_range, clip_range_vf: a "
        "number or lin_<start>, linear from start to 0 over the training)",
    ),
    "evaluation": {
        "every": Param("int", 20_000, "environment steps between evaluations", "", 1, 1e10),
        "episodes": Param("int", 50, "episodes per evaluation", "", 1, 1e6),
        "seed": Param(
            "int", 1_000_000, "first task seed of the evaluations (held out)", "", 0, 2**31 - 1
        ),
    },
    "checkpoint_every": Param("int", 50_000, "environment steps between checkpoints", "", 1, 1e10),
    "torch_threads": Param("int", 1, "torch CPU threads", "", 1, 64),
}

# Keys the runner sets itself: not for ``hyperparameters``.
RESERVED = {"policy", "env", "seed", "tensorboard_log", "verbose", "device", "_init_setup_model"}


def algorithm_class(name: str):
    """Return the SB3 (or sb3-contrib, or :mod:`agents.imitation`) class of an algorithm name."""
    if name == "dagger":
        from .imitation import DAgger

        return DAgger
    if name == "recurrent_ppo":
        from sb3_contrib import RecurrentPPO

        return RecurrentPPO
    from stable_baselines3 import PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3}[name]


def policy_class(cfg: dict) -> str:
    """Return the policy class name of a resolved config (``auto``: the algorithm's)."""
    return POLICIES[cfg["algorithm"]] if cfg["policy"] == "auto" else cfg["policy"]


def load(config=None, **overrides) -> dict:
    """Return the resolved agent config from a YAML path or mapping, with overrides (validated)."""
    if isinstance(config, str | Path) and not Path(config).is_file():
        raise ValueError(f"agent config file not found: {str(config)!r}")
    cfg = resolve(SCHEMA, load_mapping(config), **overrides)
    if policy_class(cfg) != POLICIES[cfg["algorithm"]]:
        raise ValueError(
            f"config key 'policy': {cfg['algorithm']} takes {POLICIES[cfg['algorithm']]!r}, "
            f"got {cfg['policy']!r}"
        )
    _check_hyperparameters(cfg["algorithm"], cfg["hyperparameters"])
    ids = visco_gym.env_ids()  # at call time: a task registered after import counts
    if cfg["env"] not in ids:
        raise ValueError(f"config key 'env': must be one of {ids!r}, got {cfg['env']!r}")
    spec = spec_of(cfg["env"])
    if cfg["algorithm"] == "dagger":
        if spec.teacher is None or cfg["env"] != spec.analytic_id:
            teaching = [s.analytic_id for s in TASKS.values() if s.teacher is not None]
            raise ValueError(
                f"config key 'env': algorithm 'dagger' imitates a task's teacher, offered by "
                f"{' and '.join(teaching) or 'no registered task'}; got {cfg['env']!r}"
            )
        if cfg["training_reward"] != "realized":
            raise ValueError(
                "config key 'training_reward': algorithm 'dagger' learns from its teacher's "
                f"labels, not from a reward; must be 'realized', got {cfg['training_reward']!r}"
            )
    if cfg["vec_env"] == "native":
        if cfg["env"] != spec.analytic_id:
            raise ValueError(
                f"config key 'vec_env': 'native' needs an analytic id (a native vector "
                f"environment), got env {cfg['env']!r}"
            )
        if cfg["algorithm"] == "dagger" or cfg["training_reward"] != "realized":
            raise ValueError(
                "config key 'vec_env': 'native' trains on the environment's own reward, without "
                "the per-environment wrappers of a teacher's labels or a training reward; use "
                "'dummy'"
            )
    reward = cfg["training_reward"]
    if reward != "realized" and (
        reward not in spec.training_rewards or cfg["env"] != spec.analytic_id
    ):
        offering = [s.analytic_id for s in TASKS.values() if reward in s.training_rewards]
        if not offering:
            known = sorted({"realized", *(r for s in TASKS.values() for r in s.training_rewards)})
            raise ValueError(
                f"config key 'training_reward': must be one of {known}, got {reward!r}"
            )
        raise ValueError(
            f"config key 'training_reward': {reward!r} needs env {' or '.join(offering)}, "
            f"got {cfg['env']!r}"
        )
    return cfg


# Hyperparameters SB3 also takes as a schedule over the training's progress: written
# ``lin_<start>`` (rl-baselines3-zoo's convention), linear from ``start`` to 0 at the end.
SCHEDULED = ("learning_rate", "clip_range", "clip_range_vf")


def linear_start(key: str, value) -> float | None:
    """Return the start of a ``lin_<start>`` schedule (None for a plain value), else an error."""
    if not isinstance(value, str):
        return None
    try:
        start = float(value[4:]) if value.startswith("lin_") else math.nan
    except ValueError:
        start = math.nan
    if not (math.isfinite(start) and start > 0):
        raise ValueError(
            f"config key 'hyperparameters.{key}': expected a number or lin_<start> (a linear "
            f"schedule from start > 0 to 0), got {value!r}"
        )
    return start


def _check_hyperparameters(algorithm: str, hyperparameters: dict) -> None:
    cls = algorithm_class(algorithm)
    signature = inspect.signature(cls.__init__)
    known = set(signature.parameters) - RESERVED - {"self"}
    for key, value in hyperparameters.items():
        if key not in known:
            raise ValueError(
                f"config key 'hyperparameters.{key}': not an argument of {cls.__name__}; "
                f"known: {sorted(known)}"
            )
        if key in SCHEDULED and linear_start(key, value) is not None:
            continue
        default = signature.parameters[key].default
        numeric = isinstance(default, int | float) and not isinstance(default, bool)
        if numeric and (isinstance(value, bool) or not isinstance(value, int | float)):
            raise ValueError(
                f"config key 'hyperparameters.{key}': expected a number, got {value!r}"
            )
        if isinstance(default, bool) and not isinstance(value, bool):
            raise ValueError(
                f"config key 'hyperparameters.{key}': expected true or false, got {value!r}"
            )


def default_yaml() -> str:
    """Return the agent config's defaults as commented YAML."""
    return to_yaml(SCHEMA, "Agent configuration (all keys; see agents/config.py).", "agent")
