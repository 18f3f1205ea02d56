"""PyBullet environments: the tasks of :mod:`visco_gym.tasks` played out in a physics simulation.

Same spaces, sampling, timeline and reward as the analytic twins (the task objects are shared);
the contact state comes from the simulation instead of the closed form. Each environment owns
its simulator (DIRECT, or GUI for ``render_mode="human"``); ``close()`` disconnects it. The
world is rebuilt at every reset, so the same seed gives the same episode whatever ran before.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from ..model._backend import SCALAR
from ..sim.preload_scene import PreloadScene
from ..sim.regrasp_scene import RegraspScene
from ..sim.simulator import display_available
from ..tasks.preload import PreloadTask
from ..tasks.regrasp import RegraspTask
from .analytic import _public, check_action, next_episode


class SimulatedEnv(gym.Env):
    """What the PyBullet environments share: construction, seeding, pickling, rendering."""

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 4}
    task_class: type = PreloadTask
    scene_class: type = PreloadScene

    def __init__(self, config=None, render_mode=None, **overrides):
        if render_mode not in (None, "rgb_array", "human"):
            raise ValueError(
                f"render_mode must be None, 'rgb_array' or 'human', got {render_mode!r}"
            )
        self.render_mode = render_mode
        if not display_available():  # advertise only the modes that work on this machine
            self.metadata = {**self.metadata, "render_modes": ["rgb_array"]}
        self.task = self.task_class(config, **overrides)
        self.observation_space = self.task.observation_space
        self.action_space = self.task.action_space
        self.scene = self.scene_class(self.task, gui=render_mode == "human")
        self._key: int | None = None
        self._episode = -1
        self._params: dict | None = None

    # Environments pickle: the simulator is rebuilt on the other side, and an episode under
    # way restarts from the reset (worlds are rebuilt at every reset anyway).
    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("scene")  # with it any recorder (frame hooks do not pickle)
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.scene = self.scene_class(self.task, gui=self.render_mode == "human")

    def _require_episode(self) -> dict:
        if self._params is None:
            raise RuntimeError("call reset() before step()")
        return self._params

    def render(self):
        if self.render_mode == "rgb_array":
            return self.scene.sim.render_object("gripper")
        return None

    def record(self, interval: float | None) -> list:
        """Collect RGB frames every ``interval`` s of simulated time during steps (None: stop).

        Returns the list the frames go to, as ``(time s, frame)`` pairs. Needs
        ``render_mode="rgb_array"``. Fast-forwarded holds are skipped, as in the episode.
        """
        if interval is None:
            self.scene.sim.frame_hook = None
            return []
        if self.render_mode != "rgb_array":
            raise ValueError(f"record() needs render_mode='rgb_array', got {self.render_mode!r}")
        if not (isinstance(interval, float | int) and interval > 0):
            raise ValueError(f"interval must be a time > 0 s, got {interval!r}")
        frames: list = []
        sim = self.scene.sim
        every = max(1, round(interval / sim.dt))
        sim.frame_hook = (every, lambda t: frames.append((t, sim.render_object("gripper"))))
        return frames

    def close(self):
        self.scene.close()


class PreloadEnv(SimulatedEnv):
    """``visco_gym/Preload-v0``: the Preload task in PyBullet (two fingers, viscoelastic pads).

    ``info`` after the step carries G1-G3 of the grasp the simulation holds (contacts read from
    PyBullet, stiffness from the model at the contacts' ages), survival of the physical
    perturbation test, its displacement and rotation, the in-hand sag, the ages, every reward
    term, the physics steps taken and ``action_clipped``.
    """

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._params = next_episode(self, seed)
        self._obs = np.array(self.task.observe_episode(self._params, SCALAR), dtype=np.float32)
        if self.render_mode is not None:
            self.scene.build(self._params)
        return self._obs.copy(), {"task": _public(self._params)}

    def step(self, action):
        params = self._require_episode()
        unit, clipped = check_action(action, self.action_space)
        preload, offset, force = self.task.decode(unit)
        info = self.scene.run(params, preload, offset, force)
        info.update(self.task.reward_terms(params, info, preload, force, 1.0 * info["survived"]))
        info.update(
            {"preload": preload, "offset": offset, "force": force, "action_clipped": bool(clipped)}
        )
        info["time_used"] = preload + params["hold_time"]
        self._params = None
        return self._obs.copy(), float(info["reward"]), True, False, info


class RegraspEnv(SimulatedEnv):
    """``visco_gym/Regrasp-v0``: the Regrasp task in PyBullet (three fingertips, a sphere).

    The task's transition decides what each decision does (keep, move, lift, when the test
    comes) and the simulation plays it: the sphere may drop during a move, and G1-G3 and
    survival at the test are those of the simulated grasp. ``info`` carries the task's terms
    with the simulated ones in place, ``sim_dropped``, the physics steps so far and
    ``action_clipped``.
    """

    task_class = RegraspTask
    scene_class = RegraspScene

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._params = next_episode(self, seed)
        self._state = self.task.initial_state(self._params, SCALAR)
        self._episode_obs = self.task.observe_episode(self._params, SCALAR)
        theta = float(self.task.thetas[int(self._state["theta_index"])])
        self.scene.start(self._params, theta)
        return self._observation(), {"task": _public(self._params)}

    def _observation(self) -> np.ndarray:
        progress = self.task.observe_state(self._state, SCALAR)
        return np.array(progress + self._episode_obs, dtype=np.float32)

    def step(self, action):
        params = self._require_episode()
        unit, clipped = check_action(action, self.action_space)
        before = self._state
        after, _, _, truncated, info = self.task.transition(params, before, unit, SCALAR)
        lifting = after["lifted"] > before["lifted"]
        test = bool(after["lifted"]) and after["step"] - after["lift_step"] == params["delay"]
        sim = self.scene.decide(params, after, info["regrasped"], lifting, test)
        reward = -info["regrasp_cost"] - info["time_cost"]
        metric = survival = 0.0
        survived = False
        if test and not sim["dropped"]:
            survived = bool(sim["survived"])
            metric, survival = self.task.test_reward(sim, 1.0 * survived)
            reward += metric + survival
            info.update({k: sim[k] for k in ("displacement", "rotation", "sag")})
        info.update({k: sim[k] for k in ("G1", "G2", "G3", "t_n", "t_t", "t_m")})
        info.update(
            {
                "survived": survived,
                "metric": metric,
                "survival": survival,
                "reward": reward,
                "dropped": bool(sim["dropped"]),
                "perturbed": bool(test and not sim["dropped"]),
                "physics_steps": sim["physics_steps"],
                "action_clipped": bool(clipped),
            }
        )
        terminated = bool(sim["dropped"] or test)
        self._state = after
        obs = self._observation()
        if terminated or truncated:
            self._params = None
        return obs, float(reward), terminated, bool(truncated), info
