"""The Preload task played out in PyBullet: close, preload, lift, hold, perturbation test.

The scene is rebuilt for every episode (:meth:`Simulator.reset_world`), so episodes do not
share solver state. Every physics step the pads' stiffness comes from the creep model at the
contacts' current ages (:meth:`PreloadTask.pad_stiffness`), so a held load makes the object
sink as K_t falls. The grasp metrics are computed from the contacts the simulation reports
(positions, normals, normal forces), and the perturbation test is physical: a force on the
object for ``perturbation.duration``, survived when the object stays within the tolerances of
where it was held.

Quasi-static fast-forward (``timing.fast_forward``, on by default): the preload, and the hold
once the lift's transient has died out, are not stepped at 1 kHz but jumped over
(:meth:`GraspEpisode.hold`: the object moves by the change of its quasi-static sag under the
weight, the fingers by their creep feed-forward), then stepped for a short settling time. Full
stepping is the same episode with ``fast_forward: false``.
"""

from __future__ import annotations

import math

import numpy as np

from ..assets import parallel_gripper
from ..model.backend import SCALAR
from ..tasks.common import TORSION_FRICTION_FACTOR
from ..tasks.preload import PreloadTask
from .episode import GraspEpisode
from .scene import Scene

OBJECT_HALF_DEPTH = 0.03  # m, along y
OBJECT_HALF_HEIGHT = 0.05  # m
LIFT_HEIGHT = 0.03  # m
LIFT_SPEED = 0.1  # m/s
CLOSING_TIME = 0.05  # s to ramp the grasp force
SETTLE_TIME = 0.05  # s after each phase change
TRANSIENT_TIME = 0.15  # s of the lift's transient, stepped before a fast-forward jump


class PreloadScene(Scene):
    """Runs Preload episodes in its own world (see :class:`~visco_gym.sim.scene.Scene`)."""

    # From the front, where the box hides neither pad nor finger (at 15 degrees of yaw it hid
    # one pad), on the box's place before the lift, so that the lift shows; the close-up looks
    # at the +x pad face on.
    CAMERA = {**Scene.CAMERA, "target": "object", "distance": 0.22, "yaw": 0.0, "pitch": -20.0}
    CLOSE_UP = {**CAMERA, "distance": 0.12, "yaw": 90.0, "pitch": -10.0}

    def __init__(self, task: PreloadTask, gui: bool = False, preview: bool = False, **world):
        super().__init__(task, gui, preview, **world)
        self.steps = 0  # physics steps taken in the last episode

    # --- the scene API --------------------------------------------------------------------------
    def reset(self, params: dict) -> None:
        """Take the episode; its world is built when the decision (offset, force) is known."""
        self.params = params
        if self.preview:  # a world to render before the decision
            self.build(params)

    def play(self, decision: dict) -> dict:
        """Play the episode's one decision (:meth:`run`)."""
        if self.params is None:
            raise RuntimeError("call reset() before play()")
        return self.run(self.params, decision["preload"], decision["offset"], decision["force"])

    # --- an episode -----------------------------------------------------------------------------
    def build(self, params: dict, offset: float = 0.0, force: float = 5.0):
        """Build a fresh world: ground, the episode's object, the open gripper at grasp height."""
        sim = self.sim
        sim.reset_world()
        w, mass = params["half_width"], params["mass"]
        sim.add_ground(friction=0.5)
        obj = sim.add_box(
            "object",
            (w, OBJECT_HALF_DEPTH, OBJECT_HALF_HEIGHT),
            mass,
            (0, 0, OBJECT_HALF_HEIGHT),
            params["friction"],
        )
        gripper = parallel_gripper(
            sim, (0.0, 0.0, OBJECT_HALF_HEIGHT + offset), w, self.task.config["fingertip_radius"]
        )
        # A sphere pad touches at one point, which transmits no torque about the normal by
        # itself; a soft contact does, up to (3 pi / 16) mu a N (Hertz pressure). Bullet takes
        # the product of the two bodies' spinning frictions: 1 on the pads, the length here.
        a = self.contact_radius(params, force)
        spinning = TORSION_FRICTION_FACTOR * params["friction"] * a
        sim.set_spinning_friction(obj, -1, spinning)
        for link in gripper.pad_links:
            sim.set_spinning_friction(gripper.body, link, 1.0)
        self.gripper = gripper
        return obj, gripper

    def contact_radius(self, params: dict, force: float) -> float:
        """Return the pads' contact radius (m) at ``force`` (N) as the grasp closes."""
        return self.task.pad_stiffness(params, force, 0.0, 0.0, SCALAR)[3]

    def episode(self, params: dict, offset: float, force: float, record: bool = False):
        """Build a fresh world and a :class:`GraspEpisode` in it for one grasp of ``force`` N."""
        obj, gripper = self.build(params, offset, force)
        self.last_episode = GraspEpisode(
            self.sim,
            gripper,
            obj,
            self.task.contact_law(params),
            [force, force],
            params["mass"],
            fast_forward=self.fast_forward,
            record=record or self.recording,
        )
        return self.last_episode

    def _close_preload_lift_hold(self, episode: GraspEpisode, preload: float, hold: float):
        episode.close(CLOSING_TIME, SETTLE_TIME)
        episode.hold(preload)
        episode.lift(LIFT_HEIGHT, LIFT_SPEED)
        episode.hold(hold, transient=TRANSIENT_TIME)

    def run(
        self, params: dict, preload: float, offset: float, force: float, record: bool = False
    ) -> dict:
        """Play one episode; returns the state at the test (as the analytic ``evaluate``).

        ``record`` adds ``trajectory``: time (s) and in-hand sag (m, downward displacement of
        the object relative to the palm since the grasp closed) at every physics step.
        """
        episode = self.episode(params, offset, force, record)
        self._close_preload_lift_hold(episode, preload, params["hold_time"])
        state = episode.measure()
        state["t_m"] = 0.0  # no torsional load in this task
        direction = params["direction"]
        push = params["magnitude"] * np.array([math.cos(direction), 0.0, math.sin(direction)])
        cfg = self.task.config
        state.update(episode.perturb(push, cfg["perturbation"]["duration"], cfg["tolerance"]))
        self.steps = state["physics_steps"] = episode.steps
        if record:
            state["trajectory"] = episode.trajectory()
        return state

    def pull_test(
        self,
        params: dict,
        preload: float,
        offset: float,
        force: float,
        rate: float = 20.0,
        limit: float = 200.0,
    ) -> dict:
        """Run the paper's experiment (§IV-C, Fig. 14): pull down on the object until it slips.

        Close with ``force`` (N), preload ``preload`` s, lift, hold ``params["hold_time"]`` s
        (t_2), then ramp a downward force through the centre of mass at ``rate`` N/s until the
        object slips. Returns ``peak_force`` (N, the force at the slip), ``t_n`` and ``t_t``
        (s, ages when the pull began) and ``physics_steps``; ``peak_force`` is ``inf`` when the
        grasp still holds at ``limit`` N.
        """
        if not (math.isfinite(rate) and rate > 0):
            raise ValueError(f"rate must be a finite force rate > 0 N/s, got {rate!r}")
        if not (math.isfinite(limit) and limit > 0):
            raise ValueError(f"limit must be a finite force > 0 N, got {limit!r}")
        episode = self.episode(params, offset, force)
        self._close_preload_lift_hold(episode, preload, params["hold_time"])
        t_n, t_t = episode.ages()
        peak = episode.pull(rate, limit)
        self.steps = episode.steps
        return {"peak_force": peak, "t_n": t_n, "t_t": t_t, "physics_steps": episode.steps}
