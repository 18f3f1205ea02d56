"""The Tactile Preload task played out in PyBullet: close, feel the creep, lift, carry, place.

The world is the Preload scene's (two fingers on a box, :mod:`visco_gym.sim.preload_scene`),
played one decision at a time on the task's timeline (:mod:`visco_gym.tasks.tactile_preload`):
the close at the first decision's offset and force, then a wait or a hold per control interval
(fast-forwarded quasi-statically by default, :meth:`~visco_gym.sim.episode.GraspEpisode.hold`),
the lift, and the carry: the transport's time held, then the placement's load pushed on the
object and its displacement in the hand compared with the fixture's clearance.

The task's timeline treats the close, the lift and the placement as instantaneous; the scene
plays them out (the force ramp, the palm's rise and the lift's transient, the load's ramp) with
the contacts' clocks frozen (:meth:`~visco_gym.sim.episode.GraspEpisode.freeze`), so that the
ages at every reading are the task's and a reading of the simulation can be compared with the
twin's at the same ages. The lift is a minimum-jerk rise: a step in the palm's speed would
jerk the object through the pads' friction.

The readings come from the simulation through the task's sensor (its noise and quantum):

- **indentation**: each pad's normal deflection (its normal joint), ``F / K_n(t)`` at rest;
- **contact radius**: PyBullet's contacts are points, so the radius is the pad model's
  (Hertz with the creep, Eqs. 19-20) at the normal force the simulation reports at that pad
  and the contact's age;
- **shear**: each pad's tangential deflection along the vertical since the lift began (the
  object's displacement in the hand, carried by that pad), zero before the lift;
- **force**: the normal force of each pad's contact points.

The placement: the realized load ``f m a_peak`` along ``transport.direction``, ramped over
``LOAD_RAMP`` s and held ``LOAD_HOLD`` s on the object's centre; it succeeds when the object is
still held and its displacement in the hand since the lift began, the fixture pose lowered by
the correction, stays within ``placement.translation`` per axis and its rotation within
``placement.rotation``. The reading after the carry is taken at the placement's ages before the
load comes (the static sag the twin reads once the fixture has taken the load).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.backend import SCALAR
from ..tasks.tactile_preload import TactilePreloadTask
from .episode import GraspEpisode
from .preload_scene import CLOSING_TIME, SETTLE_TIME, PreloadScene

LIFT_HEIGHT = 0.005  # m: clears the fixture's support
LIFT_SPEED = 0.025  # m/s: a minimum-jerk rise in 0.2 s, peaking at 0.72 m/s^2 (7 % of g)
TRANSIENT_TIME = 0.1  # s stepped after the rise before its reading (readings within 3 % from 0.1 s)
LOAD_RAMP = 0.05  # s the placement load rises over (slower than the grasp's ~10-100 ms period)
LOAD_HOLD = 0.05  # s it is held before the displacement is compared with the clearance


def simulated_pad(task, params: dict, force: float, t_n: float, t_t: float) -> tuple:
    """Return ``(a, K_n, K_t)`` of a pad at the normal force the simulation reports (N).

    The task's pad model (Hertz with the creep) at that force and the contact's ages (s):
    PyBullet's contacts are points. No force, no contact: a radius of 0.
    """
    a, k_n, k_t, _ = task.pad(params, max(force, 1e-9), t_n, t_t, SCALAR)
    return (float(a) if force > 0 else 0.0), float(k_n), float(k_t)


class TactilePreloadScene(PreloadScene):
    """Runs Tactile Preload episodes in its own world, one decision at a time (:class:`Scene`)."""

    def __init__(self, task: TactilePreloadTask, gui: bool = False, preview: bool = False, **world):
        super().__init__(task, gui, preview, **world)
        self.grasp: GraspEpisode | None = None
        self.lift_orientation: np.ndarray | None = None
        self.lift_tangent: list[float] = []

    def contact_radius(self, params: dict, force: float) -> float:
        """Return the pads' contact radius (m) at ``force`` (N) as the grasp closes."""
        return self.task.pad(params, force, 0.0, 0.0, SCALAR)[0]

    # --- the scene API --------------------------------------------------------------------------
    def reset(self, params: dict) -> None:
        """Take the episode; its world is built at the close (the first decision)."""
        self.params, self.grasp = params, None
        if self.preview:  # a world to render before the first decision
            self.build(params)

    def play(self, decision: dict) -> dict:
        """Play one decision interval; return the grasp, the reading and, at the carry, the test."""
        if self.params is None:
            raise RuntimeError("call reset() before play()")
        params, grasp = self.params, self.grasp
        if decision["close"]:
            grasp = self._close(params, float(decision["offset"]), float(decision["force"]))
        elif grasp is None:
            raise RuntimeError("the first decision of an episode is the close")
        elif decision["lift"]:
            self._lift()
        elif decision["carry"]:
            grasp.hold(float(decision["transport_time"]))  # the transport
            grasp.freeze()  # the placement is instantaneous in the task's timeline
        else:  # a wait before the lift or a hold after it
            grasp.hold(self.task.dt)
        # the reading (at the carry: at the placement's ages, before its load)
        state = grasp.measure()
        reading, stiffness = self.read(params, state, decision["state"]["step"] - 1.0)
        outcome = {"placed": 0.0, "dropped": 0.0}
        if decision["carry"]:
            outcome = self._place(
                params, float(decision["transport_time"]), float(decision["correction"])
            )
        self.steps = grasp.steps  # physics steps of the episode so far
        return {
            **state,
            **stiffness,
            **outcome,
            "reading": reading,
            "time": state["t_n"],
            "physics_steps": grasp.steps,
        }

    # --- the phases -----------------------------------------------------------------------------
    def _close(self, params: dict, offset: float, force: float) -> GraspEpisode:
        """Build the world and close at ``(offset, force)``: the contacts' ages start at 0."""
        self.grasp = grasp = self.episode(params, offset, force)
        grasp.freeze()
        grasp.close(CLOSING_TIME, SETTLE_TIME)
        grasp.thaw()
        return grasp

    def _lift(self) -> None:
        """Lift (the weight loads the pads) and step through the transient, clocks frozen."""
        grasp = self.grasp
        grasp.freeze()
        self.lift_orientation = grasp.orientation()
        q, _ = grasp.control.pad_state()
        self.lift_tangent = [grasp.vertical_deflection(q, p) for p in range(2)]
        grasp.lift(LIFT_HEIGHT, LIFT_SPEED, smooth=True)
        grasp.advance(TRANSIENT_TIME)
        grasp.thaw()

    def _place(self, params: dict, transport_time: float, correction: float) -> dict:
        """Push the placement's load on the object: the fixture's test (clocks frozen)."""
        grasp, task = self.grasp, self.task
        sag = grasp.sag(since_lift=True)
        held = grasp.kept() and grasp.held
        load = float(params["load_fraction"] * task.peak_load(params, transport_time))
        psi = params["direction"]
        push = load * np.array([math.cos(psi), 0.0, math.sin(psi)])
        moved, rotation, _ = grasp.push_test(
            push, LOAD_HOLD, (grasp.lift_position, self.lift_orientation), ramp=LOAD_RAMP
        )
        still_held = grasp.kept() and len(grasp.contacts()) >= 2
        tol = task.config["placement"]
        inside = (
            abs(moved[0]) <= tol["translation"]
            and abs(moved[2] + correction) <= tol["translation"]  # the pose lowered by c
            and rotation <= tol["rotation"]
        )
        return {
            "placed": float(held and still_held and inside),
            "dropped": float(not held),
            "load": load,
            "sag": sag,
            "placement_displacement": [float(moved[0]), float(moved[2])],
            "placement_rotation": rotation,
        }

    # --- the readings ---------------------------------------------------------------------------
    def read(self, params: dict, state: dict, tick: float) -> tuple[list, dict]:
        """Return the sensor's reading of the simulated grasp (``READING_FIELDS``), and ``K``.

        ``state`` is :meth:`~visco_gym.sim.episode.GraspEpisode.measure`'s; ``tick`` the
        reading's index in the episode's noise stream.
        """
        grasp, task = self.grasp, self.task
        q, _ = grasp.control.pad_state()
        forces = state["contact_forces"]
        t_n, t_t = state["t_n"], state["t_t"]
        indentation = [abs(float(x)) for x in q[:, 0]]
        pads = [simulated_pad(task, params, f, t_n, t_t) for f in forces]
        radius, k_n, k_t = (list(column) for column in zip(*pads, strict=True))
        if grasp.lifted_at is None:
            shear = [0.0, 0.0]
        else:
            shear = [self.lift_tangent[p] - grasp.vertical_deflection(q, p) for p in range(2)]
        true = [*indentation, *radius, *shear, *forces]
        reading = task.sensor.read(true, params, tick, SCALAR)
        return reading, {"K_n": k_n[0], "K_t": k_t[0], "contact_radius": radius[0]}
