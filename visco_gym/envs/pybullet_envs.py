"""PyBullet environments: the tasks of :mod:`visco_gym.tasks` played out in a physics simulation.

Same spaces, sampling, timeline and reward as the analytic twins (the task objects are shared);
the contact state comes from the simulation instead of the closed form. Each environment owns
its simulator (DIRECT, or GUI for ``render_mode="human"``); ``close()`` disconnects it.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from ..model._backend import SCALAR
from ..sim.preload_scene import PreloadScene
from ..tasks.preload import PreloadTask
from .analytic import _public, check_action, next_episode


class PreloadEnv(gym.Env):
    """``visco_gym/Preload-v0``: the Preload task in PyBullet (two fingers, viscoelastic pads).

    ``info`` after the step carries G1-G3 of the grasp the simulation holds (contacts read from
    PyBullet, stiffness from the model at the contacts' ages), survival of the physical
    perturbation test, the ages, every reward term, the physics steps taken and
    ``action_clipped``.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 4}

    def __init__(self, config=None, render_mode=None, **overrides):
        if render_mode not in (None, "rgb_array", "human"):
            raise ValueError(
                f"render_mode must be None, 'rgb_array' or 'human', got {render_mode!r}"
            )
        self.render_mode = render_mode
        self._config, self._overrides = config, overrides
        self.task = PreloadTask(config, **overrides)
        self.observation_space = self.task.observation_space
        self.action_space = self.task.action_space
        self.scene = PreloadScene(self.task, gui=render_mode == "human")
        self._key: int | None = None
        self._episode = -1
        self._params: dict | None = None
        self._obs = np.zeros(self.observation_space.shape, dtype=np.float32)

    # Environments pickle: the simulator is rebuilt on the other side (worlds are rebuilt at
    # every reset anyway).
    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("scene")
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.scene = PreloadScene(self.task, gui=self.render_mode == "human")

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._params = next_episode(self, seed)
        self._obs = np.array(self.task.observe_episode(self._params, SCALAR), dtype=np.float32)
        if self.render_mode is not None:
            self.scene.build(self._params)
        return self._obs.copy(), {"task": _public(self._params)}

    def step(self, action):
        if self._params is None:
            raise RuntimeError("call reset() before step()")
        unit, clipped = check_action(action, self.action_space)
        preload, offset, force = self.task.decode(unit)
        info = self.scene.run(self._params, preload, offset, force)
        info.update(
            self.task.reward_terms(self._params, info, preload, force, 1.0 * info["survived"])
        )
        info.update(
            {"preload": preload, "offset": offset, "force": force, "action_clipped": bool(clipped)}
        )
        info["time_used"] = preload + self._params["hold_time"]
        self._params = None
        return self._obs.copy(), float(info["reward"]), True, False, info

    def render(self):
        if self.render_mode == "rgb_array":
            return self.scene.sim.render()
        return None

    def close(self):
        self.scene.close()
