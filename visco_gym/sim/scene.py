"""The scene base: a task played out in a simulated world, one decision at a time.

A scene owns its world (a :class:`~visco_gym.sim.backend.Backend`, PyBullet's by default) and
turns the task's decisions into physics. Its API is what the simulated environments call:

- ``reset(params)``: a fresh world for the episode ``params`` (the task's record);
- ``play(decision) -> measured``: play one decision (:meth:`~visco_gym.tasks.base.Task.decide`)
  and return what the simulated grasp did: ``G1``-``G3``, ``dropped``, ``survived`` where the
  perturbation came, and whatever else the scene measures (ages, displacements, physics steps).
  The task scores it (:meth:`~visco_gym.tasks.base.Task.score`): a scene computes no reward.
"""

from __future__ import annotations

import abc
import math

import numpy as np

from .backend import Backend, display_available

__all__ = ["Scene", "display_available", "pybullet_world"]


def pybullet_world(dt: float, gui: bool) -> Backend:
    """Return a PyBullet world (the default backend), imported only when a scene needs it."""
    from .pybullet import Simulator

    return Simulator(dt=dt, gui=gui)


class Scene(abc.ABC):
    """A task played out in its own world; ``close()`` releases it.

    Parameters
    ----------
    task : Task
        The task (its ``timing`` config gives the physics step and the fast-forward).
    gui : bool
        Open a window (``render_mode="human"``).
    preview : bool
        Build the world at :meth:`reset` already, so that it can be rendered before the first
        decision (environments that render ask for it).
    world : callable
        ``world(dt, gui) -> Backend``: the physics backend (PyBullet's by default).
    """

    # Solve the constraints to convergence every step (Backend.solve_exactly): the scenes of
    # tasks whose readings are microns of contact deflection (Tactile Regrasp).
    exact_solver = False
    # The frames' camera (TinyRenderer, headless): a body to look at, its distance (m), yaw
    # and pitch (degrees) and the frame's size; an instance's ``camera`` is its own copy, to
    # change (``env.unwrapped.scene.camera.update(yaw=30)``). ``CLOSE_UP``: one pad near.
    CAMERA = {
        "target": "gripper",
        "distance": 0.25,
        "yaw": 15.0,
        "pitch": -12.0,
        "width": 640,
        "height": 480,
    }
    CLOSE_UP = {**CAMERA, "distance": 0.08}

    def __init__(self, task, gui: bool = False, preview: bool = False, world=pybullet_world):
        self.task = task
        timing = task.config["timing"]
        self.sim = world(timing["physics_dt"], gui)
        if self.exact_solver:
            self.sim.solve_exactly()
        self.fast_forward = bool(timing["fast_forward"])
        self.preview = bool(preview)
        self.params: dict | None = None
        self.camera, self.close_up = dict(self.CAMERA), dict(self.CLOSE_UP)
        self.gripper = None  # the gripper record of the world built last (its pad links)
        # Keep every physics step's time, in-hand sag and pad 0's K_n, K_t (trajectory())
        self.recording = False
        self.last_episode = None  # the GraspEpisode played last

    @abc.abstractmethod
    def reset(self, params: dict) -> None:
        """Start the episode ``params`` in a fresh world."""

    @abc.abstractmethod
    def play(self, decision: dict) -> dict:
        """Play one decision of the task; return what the simulated grasp did."""

    def initial_reading(self) -> list | None:
        """Return the sensor's reading of the world :meth:`reset` built, before any decision.

        A tactile task whose episode starts with the grasp closed reads it at once; the
        environment puts this reading, taken from the simulation, in the first observation
        (None: the scene reads nothing before the first decision).
        """
        return None

    def trajectory(self) -> dict:
        """Return the episode's recorded trajectory so far.

        ``time`` (s), in-hand ``sag`` (m) and pad 0's ``K_n``, ``K_t`` (N/m) at every physics
        step and at the end of every fast-forward jump; set ``recording = True`` before the
        episode (empty arrays otherwise).
        """
        if self.last_episode is None:
            return {key: np.zeros(0) for key in ("time", "sag", "K_n", "K_t")}
        return self.last_episode.trajectory()

    def view(self, close_up: bool = False) -> dict:
        """Return the camera of a frame: :attr:`camera` (or :attr:`close_up`), its target resolved.

        ``target`` names a body: the camera looks at where it stood when its world was built
        (a fixed frame in which the object's lift shows), offset by ``offset`` (m).
        """
        camera = dict(self.close_up if close_up else self.camera)
        name, offset = camera.pop("target"), np.asarray(camera.pop("offset", (0.0, 0.0, 0.0)))
        if name in self.sim.bodies:  # else not built yet: the world's origin
            offset = offset + self.sim.start_position(name)
        return {**camera, "target": tuple(float(x) for x in offset)}

    def render(self, close_up: bool = False) -> np.ndarray:
        """Return an RGB frame of the world through :attr:`camera` (or :attr:`close_up`)."""
        return self.sim.render(**self.view(close_up))

    def record(self, interval: float | None, pushes: bool = False) -> list:
        """Collect RGB frames every ``interval`` s of simulated time (None: stop).

        Returns the list the frames go to, as ``(time s, frame)`` pairs; with ``pushes``
        triples ``(time s, frame, push)``, ``push`` the :meth:`push_arrow` of that moment.
        """
        if interval is None:
            self.sim.frame_hook = None
            return []
        if isinstance(interval, bool) or not (
            isinstance(interval, float | int) and math.isfinite(interval) and interval > 0
        ):
            raise ValueError(f"interval must be a time > 0 s, got {interval!r}")
        frames: list = []
        sim = self.sim
        every = max(1, round(interval / sim.dt))
        if pushes:
            sim.frame_hook = (every, lambda t: frames.append((t, self.render(), self.push_arrow())))
        else:
            sim.frame_hook = (every, lambda t: frames.append((t, self.render())))
        return frames

    def push_arrow(self, length: float = 0.04) -> dict | None:
        """Return the push acting on the object now as an arrow in :attr:`camera`'s frame.

        ``{"force": N (world, 3), "start": (column, row), "end": (column, row)}``: from the
        object's centre ``length`` m along the push, projected; None when nothing pushes (the
        perturbation test and a placement's load push; see ``GraspEpisode.advance``).
        """
        episode = self.last_episode
        push = None if episode is None else episode.pushing
        if push is None or not any(push):
            return None
        force = np.asarray(push, dtype=float)
        centre = self.sim.pose(episode.object_name)[0]
        tip = centre + length * force / np.linalg.norm(force)
        start, end = self.sim.project(np.stack([centre, tip]), **self.view())
        return {"force": force, "start": tuple(start), "end": tuple(end)}

    def close(self) -> None:
        """Release the world."""
        self.sim.close()
