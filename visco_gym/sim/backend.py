"""The simulator boundary: what the phase logic and the scenes ask of a physics backend.

The backend-neutral code (:mod:`visco_gym.sim.episode`: clocks and ages, the fast-forward
solve, measuring from a contact list, judging the perturbation; the scenes) calls a world only
through :class:`Backend`, and a gripper's control only through :class:`PadControl`. The one
implementation today is PyBullet's (:mod:`visco_gym.sim.pybullet`, the only code that imports
``pybullet``); a MuJoCo backend would be a folder beside it implementing the same two
protocols, with its own gripper builder returning a :class:`~visco_gym.sim.gripper.Gripper`.

Conventions: SI units; world frame z up, the grasp plane x-z; bodies by integer id, named in
:attr:`Backend.bodies`; a joint or link by its index in its body.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from typing import Protocol

import numpy as np

from .gripper import FingerSpec, Gripper


def display_available() -> bool:
    """Return whether a GUI window can open here (PyBullet's aborts the process where not)."""
    return bool(os.environ.get("DISPLAY")) or not sys.platform.startswith("linux")


class PadControl(Protocol):
    """Control of a built gripper: pad springs with the model's stiffness, fingers, arms, lift."""

    def gains(self, k_n, k_t, k_m) -> list:
        """Per-step, per-pad spring and damper gains from stiffness of shape (steps, pads)."""

    def stepper(self, torqued: Sequence[int] = ()) -> Callable:
        """One physics step's control as a call ``apply(gains, finger_forces)``."""

    def pad_state(self, states=None) -> tuple[np.ndarray, np.ndarray]:
        """Pad joint positions and velocities, each (pads, 4): normal, t1, t2, torsion."""

    def set_axes(self, axes) -> None:
        """Set the pads' world ``(normal, t1, t2)`` after their arms turned."""

    def hold_lift(self, height: float) -> None:
        """Hold the palm ``height`` m above its start."""

    def hold_fingers(self, targets, which=None) -> None:
        """Hold fingers (indices ``which``, default all) at joint positions ``targets`` (m)."""

    def release_fingers(self, which) -> None:
        """Free fingers (indices) of their position motors before force control."""

    def hold_arms(self, angles) -> None:
        """Turn the arms to ``angles`` (rad)."""


class Backend(Protocol):
    """One simulated world: build, read, move, push, step, render.

    Attributes: ``dt`` (the physics step, s), ``time`` (simulated time, s, kept by the
    episode), ``bodies`` (name -> id), ``frame_hook`` (``(every n steps, callback(time))`` or
    None: a recorder).
    """

    dt: float
    time: float
    bodies: dict[str, int]
    frame_hook: tuple | None

    # --- lifecycle and world --------------------------------------------------------------------
    def reset_world(self) -> None:
        """Remove every body and restore gravity and the solver settings."""

    def close(self) -> None:
        """Release the physics server (idempotent)."""

    def solve_exactly(self) -> None:
        """Solve the constraints to convergence every step (no early exit on a residual)."""

    def add_ground(self, friction: float = 0.5) -> int:
        """Add the ground plane."""

    def add_box(self, name: str, half_extents, mass: float, position, friction: float) -> int:
        """Add a box."""

    def add_sphere(self, name: str, radius: float, mass: float, position, friction: float) -> int:
        """Add a sphere."""

    def add_post(self, name: str, half_extents, position) -> int:
        """Add a static box (a support)."""

    def build_gripper(self, palm_position, fingers: list[FingerSpec], **options) -> Gripper:
        """Build a gripper (registered as ``"gripper"``) with compliant pads."""

    def pad_controller(self, gripper: Gripper) -> PadControl:
        """Return the control of a built gripper."""

    def set_spinning_friction(self, body: int, link: int, value: float) -> None:
        """Set a link's torsional friction coefficient (m)."""

    def only_touch(self, body: int, links, other: str) -> None:
        """Let the links of ``body`` collide with the body named ``other`` only."""

    # --- reading --------------------------------------------------------------------------------
    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and orientation quaternion (x, y, z, w) of a named body."""

    def body_position(self, body: int) -> np.ndarray:
        """World position (m) of a body's base."""

    def start_position(self, name: str) -> np.ndarray:
        """World position (m) of a named body's base when it was added to the world."""

    def joint_position(self, body: int, joint: int) -> float:
        """Return a joint's position."""

    def link_positions(self, body: int, links) -> np.ndarray:
        """World positions of links, (links, 3)."""

    def contacts(self, body: int, other: int, link: int) -> list[tuple]:
        """Contact points ``(position, normal towards body, normal force)`` of a link."""

    # --- moving and stepping --------------------------------------------------------------------
    def set_joint(self, body: int, joint: int, position: float) -> None:
        """Put a joint at a position, at rest."""

    def move_body(self, body: int, shift, turn_y: float = 0.0) -> None:
        """Shift and turn a body's base, at rest."""

    def push(self, name: str, force) -> None:
        """Apply a world force (N) at a named body's centre of mass for the next step."""

    def twist(self, name: str, torque) -> None:
        """Apply a world torque (N m) to a named body for the next step."""

    def spin(self, name: str) -> np.ndarray:
        """Angular velocity (rad/s, world) of a named body."""

    def base_motion_functions(self, name: str) -> tuple[Callable, Callable, Callable]:
        """Return ``(orientation(), angular_velocity(), twist(torque))`` of a named body, bound.

        :meth:`pose`'s quaternion, :meth:`spin` and :meth:`twist` for per-step loops.
        """

    def step_function(self) -> Callable[[], object]:
        """Return one physics step as a no-argument call."""

    def render(self, width: int, height: int, target, distance: float, yaw: float, pitch: float):
        """Return an RGB frame (height, width, 3) of a camera looking at ``target`` (m)."""

    def render_object(self, name: str = "gripper", **camera) -> np.ndarray:
        """Return an RGB frame looking at a named body."""

    def project(self, points, width: int, height: int, target, distance: float, yaw, pitch):
        """Return the pixels ``(column, row)`` of world points (m, ``(n, 3)``) in a frame."""
