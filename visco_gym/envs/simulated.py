"""Simulated environments: the tasks of :mod:`visco_gym.tasks` played out in a physics simulation.

Same spaces, sampling, timeline and reward as the analytic twins (the task objects are shared,
and so is :meth:`~visco_gym.envs.analytic.TaskEnv.step`); the grasp is measured by the task's
scene (:class:`~visco_gym.sim.scene.Scene`) instead of the closed form. Each environment owns
its scene and the scene its simulator (DIRECT, or GUI for ``render_mode="human"``); ``close()``
disconnects it. The world is rebuilt at every reset, so the same seed gives the same episode
whatever ran before.
"""

from __future__ import annotations

from ..model.backend import SCALAR
from .analytic import TaskEnv


class SimulatedEnv(TaskEnv):
    """A task as a Gymnasium environment played out by its scene in a physics simulation.

    ``info`` after a step carries what the task scores (every reward term) and what the
    simulation measured: G1-G3 of the grasp it holds, survival of the physical perturbation,
    the contact ages, the physics steps taken and ``action_clipped``.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 4}
    simulated = True

    def __init__(self, config=None, render_mode=None, **overrides):
        from ..sim.scene import display_available

        if not display_available():  # advertise only the modes that work on this machine
            self.metadata = {**self.metadata, "render_modes": ["rgb_array"]}
        super().__init__(config, render_mode, **overrides)
        self.scene = self._new_scene()

    def _new_scene(self):
        scene_class = self.task_spec.part("scene")
        return scene_class(
            self.task, gui=self.render_mode == "human", preview=self.render_mode is not None
        )

    # Environments pickle: the simulator is rebuilt on the other side, and an episode under way
    # is replayed there, decision by decision, in a fresh world. The physics is deterministic
    # (the same calls in a fresh world give the same states), so the copy goes on exactly as
    # the original would.
    def __getstate__(self):
        """Return the state to pickle: everything but the scene (its simulator is a process)."""
        state = self.__dict__.copy()
        state.pop("scene")  # with it any recorder (frame hooks do not pickle)
        return state

    def __setstate__(self, state):
        """Restore a pickled environment: a new scene, the episode under way replayed in it."""
        self.__dict__.update(state)
        self.scene = self._new_scene()
        if self._params is not None:
            self.scene.reset(self._params)
            for decision in self._decisions:
                self.scene.play(decision)

    def begin(self, params: dict) -> None:
        """Start the episode in the scene (a fresh world)."""
        self._decisions: list[dict] = []  # what the scene has played, to replay after pickling
        self.scene.reset(params)
        reading = self.scene.initial_reading()
        if reading is not None:  # the first observation reads the simulated grasp
            self._state = self.task.initial_state(params, SCALAR, reading=reading)

    def measure(self, decision: dict) -> dict:
        """Play the decision in the scene: what the simulated grasp did."""
        self._decisions.append(decision)
        return self.scene.play(decision)

    def render(self):
        """Return an RGB frame of the simulated world (``render_mode="rgb_array"``)."""
        if self.render_mode == "rgb_array":
            return self.scene.render()
        return None

    def record(self, interval: float | None, pushes: bool = False) -> list:
        """Collect RGB frames every ``interval`` s of simulated time during steps (None: stop).

        Returns the list the frames go to, as ``(time s, frame)`` pairs (with ``pushes``:
        ``(time s, frame, push)``, the push on the object as an arrow in the frame, see
        :meth:`~visco_gym.sim.scene.Scene.push_arrow`). Needs ``render_mode="rgb_array"``.
        Fast-forwarded holds are skipped, as in the episode.
        """
        if interval is not None and self.render_mode != "rgb_array":
            raise ValueError(f"record() needs render_mode='rgb_array', got {self.render_mode!r}")
        return self.scene.record(interval, pushes)

    def close(self):
        """Disconnect the simulator."""
        self.scene.close()
