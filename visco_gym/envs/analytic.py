"""Environments of the tasks: the single-environment base, and the analytic environments.

:class:`TaskEnv` is every single environment's base (analytic and simulated): seeding, the
observation and one ``step``. :class:`AnalyticEnv` measures with the model's closed form, on
Python floats; :class:`AnalyticVectorEnv` steps N episodes at once on numpy arrays. They only
connect a task definition (sampling, observation, decision, measurement, score) to Gymnasium's
interfaces: the physics lives in the task. The per-task classes are generated from the tasks'
records (:mod:`visco_gym.registration`).

Random numbers are counter-based (:mod:`visco_gym.tasks.rng`): the vector environment seeded
with ``s`` plays the episodes of single environments seeded with ``s, s + 1, ...``, the random
numbers bitwise and the physics within float64 rounding (the single environments step with
the C library's ``math``, the vector one with numpy, whose SIMD ``exp`` and ``cbrt`` differ
from it by an ulp on some CPUs, e.g. with AVX-512; the float32 observations agree bitwise). A
single environment starts the episodes of a large block as the vector one does
(:func:`block_starts`), for the tasks whose batch draw is one episode's.
"""

from __future__ import annotations

import math
import operator
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from ..model.backend import NUMPY, SCALAR
from ..tasks.base import TaskSpec
from ..tasks.rng import (
    check_seed,
    seed_bases,
    seed_from_generator,
    uniforms_columns,
    uniforms_scalar,
)


def check_action(action, space: gym.spaces.Box, batch: int | None = None):
    """Validate an action: NaN/inf is a ValueError; out of bounds is clipped and flagged.

    Returns ``(clipped action, clipped flag)``: a list of floats for one environment, a float64
    array and a flag per environment for a batch.
    """
    if batch is not None:
        columns, clipped = check_action_columns(action, space, batch)
        return columns.T, clipped
    return check_action_values(action, space.shape, space.low.tolist(), space.high.tolist())


def check_action_values(action, shape: tuple, low: list, high: list):
    """:func:`check_action` of one action given its space's shape and bounds as lists.

    One small action: plain floats are faster than numpy here.
    """
    if type(action) is np.ndarray and action.dtype.kind == "f" and action.shape == shape:
        values = action.ravel().tolist()  # float32 or float64 entries, exact as Python floats
    else:
        values = _as_action(action, shape).ravel().tolist()
    if not all(map(math.isfinite, values)):
        raise ValueError(f"action must be finite, got {values!r}")
    if all(map(operator.le, low, values)) and all(map(operator.le, values, high)):
        return values, False
    clipped = [min(max(v, lo), hi) for v, lo, hi in zip(values, low, high, strict=True)]
    return clipped, True


def check_action_columns(actions, space: gym.spaces.Box, batch: int, bounds=None):
    """:func:`check_action` of a batch, as columns: ``(clipped (d, batch) float64, flags)``.

    The layout the tasks take (one contiguous row per action entry), so that a vector step
    converts, clips and flags its actions in a handful of whole-array operations.
    ``bounds``: the space's :func:`column_bounds`, if kept.
    """
    shape = (batch, *space.shape)
    if type(actions) is np.ndarray and actions.dtype.kind == "f" and actions.shape == shape:
        a = actions  # float32 or float64: converted exactly, once, by the copy below
    else:
        a = _as_action(actions, shape)
    columns = np.array(a.reshape(batch, -1).T, dtype=np.float64, order="C")
    low, high = column_bounds(space) if bounds is None else bounds
    clipped = np.minimum(np.maximum(columns, low), high)  # cheaper than np.clip
    flags = (clipped != columns).any(axis=0)
    # a NaN stays NaN through the clip and an inf is clipped, so either raises a flag: the
    # finiteness is checked only then (most batches have no flag)
    if np.count_nonzero(flags) and not np.isfinite(columns).all():
        raise ValueError(f"action must be finite, got {a.tolist()!r}")
    return clipped, flags


def _as_action(action, shape: tuple) -> np.ndarray:
    """Return ``action`` as a float64 array of ``shape`` (or of its size), else a ValueError."""
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"action must be numeric with shape {shape}, got {action!r}") from None
    if a.shape != shape:
        if a.size == int(np.prod(shape)):
            return a.reshape(shape)
        raise ValueError(f"action must have shape {shape}, got shape {a.shape}")
    return a


def column_bounds(space: gym.spaces.Box) -> tuple[np.ndarray, np.ndarray]:
    """Return a Box's bounds as float64 columns of shape ``(d, 1)``."""
    return tuple(np.asarray(b, dtype=np.float64).reshape(-1, 1) for b in (space.low, space.high))


def episodes_ahead(task, num_envs: int) -> int:
    """Return ``task.episodes_ahead(num_envs)``, checked to be a positive integer."""
    ahead = task.episodes_ahead(num_envs)
    if isinstance(ahead, bool) or not isinstance(ahead, int | np.integer) or ahead < 1:
        raise ValueError(
            f"{type(task).__name__}.episodes_ahead({num_envs}) must be a positive "
            f"integer (the episodes each environment draws ahead), got {ahead!r}"
        )
    return int(ahead)


class TaskEnv(gym.Env):
    """One episode of a task at a time: what every single environment shares.

    Construction from a config, counter-based seeding, the observation and one generic
    :meth:`step`: the task decides (:meth:`~visco_gym.tasks.base.Task.decide`), the
    environment's backend measures (:meth:`measure`: the model's closed form, or a simulated
    scene) and the task scores (:meth:`~visco_gym.tasks.base.Task.score`). Subclasses are
    generated per task from its record (:func:`visco_gym.registration.register_task`).

    Parameters
    ----------
    config : str, pathlib.Path, mapping or None
        Task config: a YAML path or mapping (defaults in ``configs/envs/``).
    render_mode : str or None
        One of ``metadata["render_modes"]``, or None.
    **overrides
        Config values by top-level or dotted key.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}
    task_spec: ClassVar[TaskSpec]
    simulated: ClassVar[bool] = False

    def __init__(self, config=None, render_mode=None, **overrides):
        modes = type(self).metadata["render_modes"]  # all the class has (a display may lack)
        if render_mode is not None and render_mode not in modes:
            names = [repr(m) for m in [None, *modes]]
            allowed = names[0] if len(names) == 1 else f"{', '.join(names[:-1])} or {names[-1]}"
            raise ValueError(f"render_mode must be {allowed}, got {render_mode!r}")
        self.render_mode = render_mode
        self.task = self.task_spec.make_task(config, **overrides)
        self.observation_space = self.task.observation_space
        self.action_space = self.task.action_space
        space = self.action_space
        self._action_checks = (space.shape, space.low.tolist(), space.high.tolist())
        self._key: int | None = None
        self._episode = -1
        self._draw_limit = episodes_ahead(self.task, 1)
        # (first episode, parameters, starts or None): the block next_episode drew
        self._drawn: tuple[int, list, list | None] | None = None
        self._params: dict | None = None
        self._state: dict | None = None
        self._episode_obs: list = []

    # --- the episode ----------------------------------------------------------------------------
    @property
    def params(self) -> dict | None:
        """The episode's parameters (the task's record), None between episodes."""
        return self._params

    @property
    def state(self) -> dict | None:
        """The task's state in the episode under way (None before the first reset)."""
        return self._state

    def next_episode(self, seed: int | None) -> dict:
        """Advance the episode counter and draw the next episode's parameters.

        A seed restarts the sequence; the first unseeded reset draws a key from ``np_random``.
        Every single environment samples episodes this way, so analytic and simulated
        environments seeded alike play the same tasks.

        Episodes are drawn in blocks that double from one after a seed (or a new key) up to
        the task's :meth:`~visco_gym.tasks.base.Task.episodes_ahead` of one environment: the
        uniforms of a block in one numpy pass (:func:`~visco_gym.tasks.rng.uniforms_columns`,
        bitwise :func:`~visco_gym.tasks.rng.uniforms_scalar`'s), each episode sampled as one,
        and the block handed to :meth:`~visco_gym.tasks.base.Task.prepare_episodes` (the
        tactile tasks' sensor noise: their single steps x1.12-1.17). A block of
        :data:`BATCH_STARTS` or more of a task with
        :attr:`~visco_gym.tasks.base.Task.batch_starts` is drawn as a native vector
        environment draws its episodes (:func:`block_starts`: their initial states and
        observations too). The doubling keeps a reset that reseeds every episode as cheap as
        one draw.
        """
        return self._next_start(seed)[0]

    def _next_start(self, seed: int | None) -> tuple[dict, tuple | None]:
        """Return :meth:`next_episode`'s parameters and the episode's start, if drawn.

        The start is ``(initial state, episode observation)`` where the block drew them
        (:func:`block_starts`), None where the reset computes them.
        """
        if seed is not None:
            self._key, self._episode, self._drawn = int(seed), 0, None
        elif self._key is None:
            self._key, self._episode, self._drawn = seed_from_generator(self.np_random), 0, None
        else:
            self._episode += 1
        first, episodes, starts = self._drawn or (0, (), None)
        if self._episode < first + len(episodes):
            i = self._episode - first
            return episodes[i], None if starts is None else starts[i]
        task, first = self.task, self._episode
        size = min(2 * len(episodes), self._draw_limit) if episodes else 1
        starts = None
        if size == 1:  # one episode: plain floats cost less than numpy
            episodes = [task.sample(uniforms_scalar(self._key, first, task.random_slots))]
        else:
            keys = np.full(size, self._key, dtype=np.uint64)
            counters = np.arange(first, first + size, dtype=np.uint64)
            u = uniforms_columns(keys, counters, task.random_slots)
            if size >= BATCH_STARTS and task.batch_starts:
                episodes, starts = block_starts(task, u)
            else:
                episodes = [task.sample(row) for row in u.T.tolist()]
            task.prepare_episodes(episodes)
        self._drawn = (first, episodes, starts)
        return episodes[0], None if starts is None else starts[0]

    def _observation(self) -> np.ndarray:
        # Values lie in [-1, 1] up to float64 rounding, which the float32 cast absorbs.
        progress = self.task.observe_state(self._state, SCALAR)
        return np.array(progress + self._episode_obs, dtype=np.float32)

    def begin(self, params: dict) -> None:
        """Start an episode in the backend (nothing to do for the analytic model)."""

    def measure(self, decision: dict) -> dict:
        """Measure the grasp a decision leaves: here the model's closed form."""
        return self.task.measure(self._params, decision, SCALAR)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start the next episode (``seed``, an integer in [0, 2**64), restarts the tasks)."""
        if seed is not None:
            check_seed(seed)  # before Gymnasium's reset: a bad seed changes nothing
        super().reset(seed=seed)
        self._params, start = self._next_start(seed)
        if start is None:
            self._state = self.task.initial_state(self._params, SCALAR)
            self._episode_obs = self.task.observe_episode(self._params, SCALAR)
        else:  # drawn with its block (each start is its episode's own, used once)
            self._state, self._episode_obs = start
        self.begin(self._params)
        self._obs = self._observation()
        return self._obs.copy(), {"task": dict(self._params)}

    def step(self, action):
        """Take one decision: the task decides, the backend measures, the task scores."""
        params = self._params
        if params is None:
            raise RuntimeError("call reset() before step()")
        unit, clipped = check_action_values(action, *self._action_checks)
        task = self.task
        decision = task.decide(params, self._state, unit, SCALAR)
        measured = self.measure(decision)
        state, reward, terminated, truncated, info = task.score(params, decision, measured, SCALAR)
        info["action_clipped"] = bool(clipped)
        self._state = state
        if len(self._obs) > len(self._episode_obs):  # the observation shows progress
            # a new array, handed out as it is: the next step makes another
            self._obs = obs = self._observation()
        else:  # the episode's observation again: a copy, as the caller may write into it
            obs = self._obs.copy()
        if terminated or truncated:
            self._params = None  # a finished episode takes no more steps
        return obs, float(reward), bool(terminated), bool(truncated), info


def _rows(values, size: int) -> np.ndarray:
    """Return ``values`` (arrays of ``size`` or floats, which broadcast) as the rows of a block."""
    block = np.empty((len(values), size))
    for row, value in zip(block, values, strict=True):
        row[...] = value
    return block


# A single environment's block of at least this many episodes is drawn on numpy, as a native
# vector environment draws its episodes (for a task with ``batch_starts``): below it the
# draw's ~100 numpy calls cost about as much as drawing the episodes one by one, or more
# (measured per episode, on numpy against one by one: Tactile Regrasp 27 against 28 us at 16,
# 15 against 25 at 32, 10 against 23 at 64; Tactile Preload 15 against 18 at 16, 9 against 15
# at 32; Preload 29 against 18 at 16, 16 against 15 at 32, 10 against 14 at 64).
BATCH_STARTS = 32


def block_starts(task, u: np.ndarray) -> tuple[list[dict], list[tuple[dict, list]]]:
    """Return a block of episodes drawn on numpy, as Python floats: ``(parameters, starts)``.

    ``u``: the block's uniforms, a row per slot (:func:`~visco_gym.tasks.rng.uniforms_columns`).
    The task's batch path (``sample``, ``initial_state`` and ``observe_episode`` on numpy, what
    :meth:`AnalyticVectorEnv._draw` computes) split into one episode's floats each: its
    parameters, and its start ``(initial state, episode observation)``. For a task whose
    batch path computes the same numbers as one episode at a time
    (:attr:`~visco_gym.tasks.base.Task.batch_starts`: bitwise where numpy's ``pow``, ``log``
    and ``cbrt`` are the C library's, as on AVX2 machines; within an ulp where numpy has SIMD
    versions, e.g. with AVX-512, as between the single and the vector environments); a
    reading history arrives as its float32 observation entries (what the observation shows
    of it).
    """
    size = u.shape[1]
    params = task.sample(u)
    state = task.initial_state(params, NUMPY)
    observed = task.observe_episode(params, NUMPY)
    episodes = _episode_rows(params, size)
    states = _episode_rows(state, size)
    obs = _rows(observed, size).T.tolist() if observed else [[] for _ in range(size)]
    return episodes, list(zip(states, obs, strict=True))


def _episode_rows(values: dict, size: int) -> list[dict]:
    """Split a batch's entries (a value, or a row per episode) into ``size`` dicts of floats."""
    columns = []
    for value in values.values():
        block = np.asarray(value, dtype=float)
        if block.ndim < 2 and block.shape != (size,):  # a constant: broadcast (a view, ~3 us)
            block = np.broadcast_to(block, (size,))
        columns.append(block.tolist())
    if not columns:  # (an empty state: zip would give no rows at all)
        return [{} for _ in range(size)]
    keys = list(values)
    rows = zip(*columns, strict=True)  # each row as long as the keys, so no strict= per row
    # (a keyword costs zip ~0.3 us on Python 3.11, see Sensor.read; here once an episode)
    return [dict(zip(keys, row)) for row in rows]  # noqa: B905


def next_episode(env: TaskEnv, seed: int | None) -> dict:
    """Draw an environment's next episode (the function before 0.2; see TaskEnv.next_episode)."""
    return env.next_episode(seed)


class AnalyticEnv(TaskEnv):
    """A task as a Gymnasium environment, computed analytically (one episode, Python floats).

    ``info`` after a step carries the metrics G1-G3, survival, the contact ages, time used,
    every reward term and ``action_clipped``.
    """

    def __init__(self, config=None, render_mode=None, **overrides):
        super().__init__(config, render_mode, **overrides)
        self._frame = self.task_spec.part("frame")
        self._shown: tuple | None = None  # (params, state, last step info) for render()

    def begin(self, params: dict) -> None:
        """Show the episode's start."""
        self._shown = (params, self._state, None)

    def step(self, action):
        """Take one decision (see :meth:`TaskEnv.step`)."""
        params = self._params  # the base forgets them once the episode ends
        out = super().step(action)
        self._shown = (params, self._state, out[4])
        return out

    def render(self):
        """Return a schematic RGB frame of the episode (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            return None
        if self._shown is None:
            raise RuntimeError("call reset() before render()")
        return self._frame(self.task, *self._shown)


# Restarts at once that a native vector environment draws directly, not from its queue. The
# queue pays where a draw's fixed cost (~0.1 ms Tactile Preload, ~0.35 ms Tactile Regrasp)
# outweighs its copies: measured at x1024, Tactile Regrasp's ~150 restarts a step gain ~7 %,
# Tactile Preload's ~200 lose ~3 %, and Preload's 1024 (every environment, every step)
# ran 21 % more instructions through the queue over 40 steps (compare_envs.py --instructions).
DIRECT_DRAW = 512


def _batched(value, num_envs: int) -> np.ndarray:
    """Return a state entry over ``num_envs`` environments: a value or a row (2-D) each."""
    value = np.asarray(value)
    shape = (num_envs, *value.shape[1:]) if value.ndim == 2 else (num_envs,)
    return np.broadcast_to(value, shape).copy()


def _over_envs(value, dtype, num_envs: int) -> np.ndarray:
    """Return a step's reward or flag as an array over envs (itself when it is one already)."""
    if type(value) is np.ndarray and value.shape == (num_envs,):
        return value if value.dtype == dtype else value.astype(dtype)
    out = np.empty(num_envs, dtype=dtype)  # (np.broadcast_to costs ~10x as much)
    out[...] = value
    return out


def _held_ids(held: dict) -> set:
    """Return the ids of the arrays ``held`` (a step's ``info``) has, or has a view of."""
    return {id(v) if v.base is None else id(v.base) for v in held.values() if type(v) is np.ndarray}


def _writable(state: dict, keys, shown: set) -> set:
    """Return the ``keys`` of ``state`` whose arrays a restart may write its rows into.

    Not an array the caller may hold: one of ``shown`` (:func:`_held_ids` of a step's
    ``info``), a view (of the parameters or of another array), one that two entries share, a
    read-only one. What is left is the step's own new arrays
    (:meth:`~visco_gym.tasks.base.Task.decide` and :meth:`~visco_gym.tasks.base.Task.score`
    return new arrays for what they change) and the environment's own copies.
    """
    ids = [id(v) for v in state.values()]
    shared = {i for i in ids if ids.count(i) > 1} if len(set(ids)) < len(ids) else ()
    return {
        key
        for key in keys
        if id(value := state[key]) not in shown
        and id(value) not in shared
        and type(value) is np.ndarray
        and value.base is None  # owns its data
        and value.flags.writeable
    }


def _stack_info(info: dict, num_envs: int, mask: np.ndarray) -> dict:
    """Gymnasium's vector-info layout: each key an array over envs plus a ``_key`` mask."""
    out = dict(info)
    for key, value in info.items():
        if type(value) is not np.ndarray or value.ndim == 0:  # a float, or a list of them
            value = np.asarray(value)
            out[key] = np.full(num_envs, value) if value.ndim == 0 else value
    out.update(dict.fromkeys(["_" + key for key in info], mask))  # (one update: ~2x faster)
    return out


class AnalyticVectorEnv(gym.vector.VectorEnv):
    """N episodes of a task stepped together with numpy (``make_vec(..., "vector_entry_point")``).

    ``autoreset_mode``: ``"NextStep"`` (Gymnasium's default) or ``"SameStep"``. In ``SameStep``
    a finished environment's last observation and step info are in ``info["final_obs"]`` and
    ``info["final_info"]`` (Gymnasium's layout) and, unlike a ``SyncVectorEnv``, its step info
    stays at the top level too (its next episode's is in the next step's ``info``).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}
    task_spec: ClassVar[TaskSpec]

    def __init__(
        self,
        num_envs: int = 1,
        config=None,
        autoreset_mode="NextStep",
        render_mode=None,
        **overrides,
    ):
        if not isinstance(num_envs, int | np.integer) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(
                f"render_mode: the native vector environments do not render, got {render_mode!r}"
            )
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(
                f"autoreset_mode must be 'NextStep' or 'SameStep', got {autoreset_mode!r}"
            ) from None
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(
                f"autoreset_mode must be 'NextStep' or 'SameStep', got {autoreset_mode!r}"
            )
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.autoreset_mode = mode
        self.num_envs = int(num_envs)
        self.task = self.task_spec.make_task(config, **overrides)
        self.single_observation_space = self.task.observation_space
        self.single_action_space = self.task.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._obs_size = int(np.prod(self.single_observation_space.shape))
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._action_bounds = column_bounds(self.single_action_space)
        self._keys = np.zeros(self.num_envs, dtype=np.uint64)
        self._episodes = np.zeros(self.num_envs, dtype=np.uint64)
        self._hashed = seed_bases(self._keys)
        self._params: dict | None = None
        self._state: dict | None = None
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._ahead = episodes_ahead(self.task, self.num_envs)
        self._queue: dict | None = None  # the episodes drawn ahead (_refill), per reset
        self._block_free = False  # whether no info returned holds the parameters' block
        # the state entries whose arrays no one else holds: a restart writes into them
        self._own: set = set()

    # --- episodes -------------------------------------------------------------------------------
    def _draw(self, envs: np.ndarray, episodes: np.ndarray) -> tuple[dict, dict, np.ndarray]:
        """Return episodes ``episodes`` of the environments ``envs`` (one each, any order).

        ``(params, initial state, episode observation rows)``: pure functions of each
        environment's key and episode counter, so an episode drawn ahead is the one drawn
        when it starts.
        """
        u = uniforms_columns(self._keys[envs], episodes, self.task.random_slots, self._hashed[envs])
        params = self.task.sample(u)  # a block, a row per slot (a batch draws rows at once)
        state = self.task.initial_state(params, NUMPY)
        return params, state, self._episode_observation(params, len(envs))

    def _refill(self, restarting: np.ndarray) -> None:
        """Draw every environment's next :attr:`_ahead` episodes that are not drawn yet.

        Restarts take their episodes from this queue: one draw of many episodes every few
        steps instead of one of a few at every step. A draw's ~100 numpy calls cost nearly the
        same for 50 episodes as for 1000 (measured: Tactile Regrasp 0.39 and 0.96 ms), and
        its restarts took a quarter of a Tactile Regrasp step at x1024. Each episode is drawn
        once; the environments ``restarting`` need their current episode, the others the one
        after it. In ``SameStep`` the queue also holds each episode's first observation, which
        a restart hands out as it is: computed with the draw's batch, not for the few
        restarted rows of each step (x1.007-1.010 at x1024, ``benchmarks/ab_functions.py``).
        """
        n, ahead = self.num_envs, self._ahead
        # episode counters as intp here (uint64 arithmetic is slower; 2**63 episodes are
        # beyond any run), as uint64 for the draw's counters
        needed = self._episodes.astype(np.intp) + 1
        needed[restarting] -= 1
        queue = self._queue
        start = needed if queue is None else np.maximum(queue["end"], needed)
        counts = needed + ahead - start
        envs = np.repeat(np.arange(n), counts)
        first = np.cumsum(counts) - counts  # each environment's first entry in the draw
        episodes = np.repeat(start, counts) + (np.arange(len(envs)) - np.repeat(first, counts))
        params, state, episode_obs = self._draw(envs, episodes.astype(np.uint64))
        # a flat row per (environment, slot), the parameters and the state's columns in one
        # block: a restart gathers them with one index array in a few calls, each episode's
        # numbers side by side (a row of the block: a few cache lines, where a column each
        # cost a cache miss per number, ~35 us a Tactile Regrasp step at x1024)
        rows = envs * ahead + episodes % ahead
        if queue is None:  # shaped by the first draw
            wide = {key: v for key, v in state.items() if np.ndim(v) == 2}
            narrow = tuple(key for key in state if key not in wide)
            queue = self._queue = {
                "narrow": narrow,  # the state's columns, after the parameters'
                "columns": np.empty((n * ahead, len(self._param_keys) + len(narrow))),
                "wide": {
                    key: np.empty((n * ahead, *v.shape[1:]), dtype=v.dtype)
                    for key, v in wide.items()
                },
                "obs": np.empty((n * ahead, episode_obs.shape[1]), dtype=episode_obs.dtype),
            }
            if self.autoreset_mode == AutoresetMode.SAME_STEP:
                queue["start"] = np.empty((n * ahead, self._obs_size), dtype=np.float32)
        values = [*(params[key] for key in self._param_keys), *(state[k] for k in queue["narrow"])]
        queue["columns"][rows] = _rows(values, len(rows)).T  # (floats among them broadcast)
        for key, block in queue["wide"].items():
            block[rows] = state[key]
        queue["obs"][rows] = episode_obs
        if "start" in queue:
            queue["start"][rows] = self._assemble(state, episode_obs)
        queue["end"] = needed + ahead

    def _take(
        self, index: np.ndarray
    ) -> tuple[dict, dict, np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Return the current episodes of the environments ``index`` from the queue.

        ``(params, initial state, episode observation rows, the parameters' block, first
        observations)``: the block is the parameters as the rows of one array (what a restart
        writes in one call, where a list of them costs ~9 us more), the first observations
        the rows the queue holds in ``SameStep``; each None for a direct draw.

        A batch of :data:`DIRECT_DRAW` restarts or more is drawn as it is: it spreads the
        draw's fixed cost itself, and the queue's copies would only add to it (the queue
        stays valid: an episode is the same whoever draws it).
        """
        episodes = self._episodes[index]
        if len(index) >= DIRECT_DRAW:
            return (*self._draw(index, episodes), None, None)
        counters = episodes.astype(np.intp)
        if self._queue is None or np.count_nonzero(counters >= self._queue["end"][index]):
            self._refill(index)
        queue, ahead = self._queue, self._ahead
        rows = index * ahead + counters % ahead
        columns = queue["columns"].take(rows, axis=0).T  # a row per key: views, strided
        n_params, wide = len(self._param_keys), queue["wide"]
        params = dict(zip(self._param_keys, columns[:n_params], strict=True))
        narrow = dict(zip(queue["narrow"], columns[n_params:], strict=True))
        state = {
            key: wide[key].take(rows, axis=0) if key in wide else narrow[key] for key in self._state
        }
        start = queue["start"].take(rows, axis=0) if "start" in queue else None
        return params, state, queue["obs"].take(rows, axis=0), columns[:n_params], start

    def _restart(self, index: np.ndarray) -> tuple[dict, np.ndarray | None]:
        """Start new episodes in the environments ``index`` (their counters advanced already).

        Returns their initial state (the rows ``index`` of the new state) and their first
        observations if the queue holds them (else None).
        """
        params, state, episode_obs, taken, start = self._take(index)
        # The parameters are the rows of one block: one write for all of them, in place unless
        # an ``info`` returned holds the block (a reset's does), then into a copy.
        if self._block_free:
            block = self._param_block
        else:
            block = self._param_block.copy()
            self._set_params(block)
            self._block_free = True
        if taken is not None:  # the queue's: one array already
            block[:, index] = taken
        else:  # a direct draw: its values by key
            values = [params[key] for key in self._param_keys]
            if all(type(v) is np.ndarray and v.shape == index.shape for v in values):
                block[:, index] = values
            else:  # floats among them: row by row
                for row, value in zip(block, values, strict=True):
                    row[index] = value
        for key, value in state.items():
            if key in self._own:  # no one else holds it: the rows in place
                self._state[key][index] = value
            else:  # an ``info`` returned (or about to be) holds it: it keeps its values
                column = self._state[key].copy()
                column[index] = value
                self._state[key] = column
                self._own.add(key)
        self._episode_obs[index] = episode_obs
        return state, start

    def _set_params(self, block: np.ndarray) -> None:
        """Keep the episodes' parameters: ``block`` has a row per key of :attr:`_param_keys`."""
        self._param_block = block
        self._params = dict(zip(self._param_keys, block, strict=True))

    def _episode_observation(self, params: dict, n: int) -> np.ndarray:
        columns = self.task.observe_episode(params, NUMPY)
        obs = np.empty((n, len(columns)), dtype=np.float32)
        if all(type(c) is np.ndarray and c.shape == (n,) for c in columns):
            obs[...] = np.array(columns).T  # one cast for the block (columns of floats below)
        else:
            for i, column in enumerate(columns):
                obs[:, i] = column
        return obs  # in [-1, 1] up to float64 rounding, absorbed by the cast

    def _observation(self, index: np.ndarray | None = None, state: dict | None = None):
        """Progress entries (computed) and episode entries (cached at each episode's start).

        A progress entry is a column (one value per environment) or a block of columns (a
        2-D array, e.g. a reading history). ``index``: only those environments' rows, whose
        state is ``state`` (as a restart returns it).
        """
        if index is None:
            return self._assemble(self._state, self._episode_obs)
        if state is None:
            state = {key: value[index] for key, value in self._state.items()}
        return self._assemble(state, self._episode_obs[index])

    def _assemble(self, state: dict, episode_obs: np.ndarray) -> np.ndarray:
        """Return the observations of episodes in ``state`` with their episode entries."""
        progress = self.task.observe_state(state, NUMPY)
        obs = np.empty((len(episode_obs), self._obs_size), dtype=np.float32)
        i = 0
        for entry in progress:
            if type(entry) is np.ndarray and entry.ndim == 2:
                width = entry.shape[1]
                obs[:, i : i + width] = entry
                i += width
            else:
                obs[:, i] = entry
                i += 1
        if i + episode_obs.shape[1] != self._obs_size:
            raise ValueError(
                f"{type(self.task).__name__}: its observation entries add up to "
                f"{i + episode_obs.shape[1]}, its observation space has {self._obs_size}"
            )
        obs[:, i:] = episode_obs
        return obs

    def reset(self, *, seed=None, options: dict | None = None):
        """Start every episode (``seed``: an int for seeds s, s + 1, ..., or a list).

        Seeds are integers in [0, 2**64) (:func:`~visco_gym.tasks.rng.check_seed`); an int
        seed's ``num_envs`` seeds must all lie below 2**64.
        """
        if seed is None:
            super().reset()
            keys = np.array(
                [seed_from_generator(self.np_random) for _ in range(self.num_envs)], dtype=np.uint64
            )
        elif isinstance(seed, int | np.integer) and not isinstance(seed, bool):
            first = check_seed(seed, self.num_envs)
            keys = np.arange(self.num_envs, dtype=np.uint64) + np.uint64(first)
            super().reset(seed=first)  # checked first: a bad seed changes nothing
        else:
            if (
                isinstance(seed, str | bytes)
                or not hasattr(seed, "__len__")  # a bool, a float: neither an int nor a list
                or len(seed) != self.num_envs
                or any(s is None for s in seed)
            ):
                raise ValueError(
                    f"seed must be an int or a list of {self.num_envs} ints, got {seed!r}"
                )
            ints = [check_seed(s, name=f"seed[{i}]") for i, s in enumerate(seed)]
            keys = np.array(ints, dtype=np.uint64)
            super().reset()
            # Gymnasium seeds its generator from one int: the list's seeds key it together
            self.np_random = np.random.default_rng(ints)
        self._keys = keys
        self._episodes = np.zeros(self.num_envs, dtype=np.uint64)
        self._hashed = seed_bases(self._keys)  # each restart draws from its env's hashed seed
        params, state, episode_obs = self._draw(np.arange(self.num_envs), self._episodes)
        self._param_keys = tuple(params)
        self._set_params(_rows(list(params.values()), self.num_envs))
        self._block_free = False  # the info below holds it
        self._state = {k: _batched(v, self.num_envs) for k, v in state.items()}
        self._own = set(self._state)  # copies of the draw's
        self._episode_obs = episode_obs
        self._queue = None  # the episodes ahead are the new seeds' (drawn at the first restart)
        self._autoreset[:] = False
        return self._observation(), {"task": dict(self._params)}

    def step(self, actions):
        """Take one decision in every environment (autoreset as ``autoreset_mode`` says)."""
        if self._params is None:
            raise RuntimeError("call reset() before step()")
        unit, clipped = check_action_columns(
            actions, self.single_action_space, self.num_envs, self._action_bounds
        )
        n = self.num_envs
        resetting = self._autoreset.copy()
        restarting = np.count_nonzero(resetting) > 0  # (cheaper than .any(), as below)
        if restarting:  # NEXT_STEP: these envs start their next episode instead of stepping
            index = resetting.nonzero()[0]
            self._episodes[index] += np.uint64(1)
            started, _ = self._restart(index)
        before = self._state
        state, reward, terminated, truncated, info = self.task.transition(
            self._params, before, tuple(unit), NUMPY
        )
        reward, terminated, truncated = (
            _over_envs(reward, float, n),
            _over_envs(terminated, bool, n),
            _over_envs(truncated, bool, n),
        )
        # the entries the step changed, and those of them that are new arrays (not one of the
        # state's before, which an earlier info may hold)
        changed = [key for key, value in state.items() if value is not before[key]]
        old = {id(value) for value in before.values()}
        own = {key for key in changed if id(state[key]) not in old}
        own.update(key for key in self._own if key not in changed)
        shown = _held_ids(info)  # the arrays this step's info holds, which keep their values
        if restarting:  # their step was a reset: no reward, state as restarted
            reward = np.where(resetting, 0.0, reward)
            terminated, truncated = terminated & ~resetting, truncated & ~resetting
            rows = resetting[:, None]  # for state entries with columns of their own
            state = dict(state)
            fresh = _writable(state, own, shown)
            for key in changed:  # (an entry the step left alone is as restarted already)
                if key in fresh:  # the step's own new array: the restarted rows in place
                    state[key][index] = started[key]
                else:  # one this step's info holds, or not the step's own: a new array
                    mask = resetting if np.ndim(state[key]) < 2 else rows
                    state[key] = np.where(mask, before[key], state[key])
                    own.add(key)
        self._state = {**before, **state}
        # what the next restart may write into: but for what this step's info holds
        self._own = _writable(self._state, own, shown)
        if id(self._param_block) in shown:  # the info shows parameters: a restart copies them
            self._block_free = False
        info = _stack_info(info, n, ~resetting)
        info["action_clipped"], info["_action_clipped"] = clipped & ~resetting, ~resetting
        done = terminated | truncated
        obs = self._observation()
        if self.autoreset_mode == AutoresetMode.SAME_STEP and np.count_nonzero(done):
            # Gymnasium's layout (final_obs, final_info); the top level keeps the step's info too
            info["final_info"], info["_final_info"] = dict(info), done
            info["final_obs"], info["_final_obs"] = obs, done
            index = done.nonzero()[0]
            self._episodes[index] += np.uint64(1)
            started, start = self._restart(index)
            obs = obs.copy()  # the restarted environments' rows anew, the others' as they were
            obs[index] = self._observation(index, started) if start is None else start
            self._autoreset[:] = False
        else:
            self._autoreset = done
        return obs, reward.astype(np.float64), terminated.copy(), truncated.copy(), info

    def close(self, **kwargs: Any) -> None:
        """End the episodes."""
        self._params = None
