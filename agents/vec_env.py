"""An SB3 ``VecEnv`` over a task's native vector environment: one process, numpy-batched.

SB3's ``DummyVecEnv`` steps its environments one by one in Python; the analytic twins have a
native vector environment (``gym.make_vec(id, vectorization_mode="vector_entry_point")``) that
steps them all in a handful of numpy calls and plays the episodes of single environments seeded
``s, s + 1, ...`` (the float64 physics within an ulp or so: :mod:`visco_gym.envs.analytic`).
:class:`NativeVecEnv` presents it to SB3: Gymnasium's ``SameStep`` autoreset is SB3's
convention (the observation after a last step is the next episode's first, the last one in
``info["terminal_observation"]``), and the per-environment ``info`` dicts SB3 expects are views
that read the vector environment's arrays only for the keys asked (SB3's own loop asks two).
Wrapped in SB3's ``VecMonitor`` for the episode statistics, it trains bit for bit as the same
environments in a ``DummyVecEnv`` of ``Monitor``-wrapped single environments: SB3 learns from
float32 observations and rewards, and an ulp of the float64 value moves a float32 only on a
rounding boundary, about once in 2**29 (tests/agents/test_native_vec_env.py: the same weights).
"""

from __future__ import annotations

from collections.abc import MutableMapping

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv


class StepInfo(MutableMapping):
    """Environment ``index``'s ``info`` of a vector step, read from its arrays on demand.

    Keys set on it (SB3 adds ``terminal_observation``, ``TimeLimit.truncated``, ``episode``)
    are its own; ``info.copy()`` is another such view (its own keys copied: SB3's
    ``VecMonitor`` copies the info of every finished episode), ``dict(info)`` every value.
    """

    __slots__ = ("_index", "_own", "_vector")

    def __init__(self, vector: dict, index: int):
        self._vector, self._index, self._own = vector, index, {}

    def _present(self, key) -> bool:
        mask = self._vector.get(f"_{key}")
        return key in self._vector and (mask is None or bool(mask[self._index]))

    def __getitem__(self, key):
        """Return a key set on this view, or the environment's value of a key its step has."""
        if key in self._own:
            return self._own[key]
        if not (isinstance(key, str) and not key.startswith("_") and self._present(key)):
            raise KeyError(key)
        value = self._vector[key][self._index]
        return value.item() if isinstance(value, np.generic) else value

    def __setitem__(self, key, value) -> None:
        """Set a key on this view (the vector arrays are not changed)."""
        self._own[key] = value

    def __delitem__(self, key) -> None:
        """Delete a key set on this view; the environment's are read-only."""
        if key in self._own:
            del self._own[key]
        else:
            raise KeyError(f"{key!r} is the vector environment's (read-only)")

    def __iter__(self):
        """Iterate over the keys set on this view, then the environment's."""
        vector_keys = [k for k in self._vector if not k.startswith("_") and self._present(k)]
        yield from dict.fromkeys([*self._own, *vector_keys])

    def __len__(self) -> int:
        """Return how many keys the view has."""
        return sum(1 for _ in self)

    def copy(self) -> StepInfo:
        """Return another view of the same step, with a copy of the keys set on this one."""
        twin = StepInfo(self._vector, self._index)
        twin._own = dict(self._own)
        return twin


class NativeVecEnv(VecEnv):
    """SB3's ``VecEnv`` interface over ``gym.make_vec(env_id, num_envs, "vector_entry_point")``.

    Parameters
    ----------
    env_id : str
        A registered id with a native vector environment (the analytic twins).
    num_envs : int
        How many environments step together.
    env_config : dict, optional
        Config overrides, as ``gym.make`` takes them.

    Seeding follows SB3 (``seed(s)`` seeds environment ``i`` with ``s + i`` at the next reset),
    which is the native environment's own convention, so the seeds must be consecutive.
    """

    def __init__(self, env_id: str, num_envs: int, env_config: dict | None = None):
        spec = gym.spec(env_id)
        if spec.vector_entry_point is None:
            raise ValueError(
                f"vec_env 'native' needs an id with a native vector environment (the analytic "
                f"twins); {env_id!r} has none"
            )
        self.venv = gym.make_vec(
            env_id,
            num_envs=num_envs,
            vectorization_mode="vector_entry_point",
            autoreset_mode="SameStep",
            **(env_config or {}),
        )
        super().__init__(
            num_envs, self.venv.single_observation_space, self.venv.single_action_space
        )
        self.env_id = env_id
        self._actions: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        """Reset every environment (seeded by a preceding :meth:`seed`)."""
        seeds = list(self._seeds)
        seed = seeds[0]
        if seed is not None and seeds != list(range(seed, seed + self.num_envs)):
            raise ValueError(f"NativeVecEnv seeds must be consecutive (s, s + 1, ...), got {seeds}")
        options = self._options[0] if self._options and self._options[0] else None
        obs, info = self.venv.reset(seed=seed, options=options)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [StepInfo(info, i) for i in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        """Keep the actions for :meth:`step_wait`."""
        self._actions = actions

    def step_wait(self):
        """Step every environment; a finished one is already reset (SB3's convention)."""
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = np.logical_or(terminated, truncated)
        infos = [StepInfo(info, i) for i in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, np.asarray(rewards, dtype=np.float32), dones, infos

    def close(self) -> None:
        """Close the vector environment."""
        self.venv.close()

    def get_attr(self, attr_name: str, indices=None) -> list:
        """Return the attribute of the vector environment once per index asked."""
        value = getattr(self.venv, attr_name)
        return [value] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        """Set an attribute of the vector environment (shared by all its environments)."""
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
        """Call a method of the vector environment once; its result once per index asked."""
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result] * len(self._get_indices(indices))

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        """Return False for each index: the native environment wears no Gymnasium wrapper."""
        return [False] * len(self._get_indices(indices))

    def get_images(self):
        """Training renders nothing: a native vector environment has no frames."""
        raise NotImplementedError("NativeVecEnv renders no frames; use vec_env 'dummy' to film")
