"""A PyBullet world that owns its own physics client (no global state): the PyBullet backend.

Each :class:`Simulator` connects its own client (``DIRECT`` headless, ``GUI`` for
``render_mode="human"``), keeps a name -> body id map of what it built, steps at a fixed time step
with the configured solver settings, renders headless with TinyRenderer and disconnects on
:meth:`close` (also as a context manager). Rebuilding the world on every episode
(:meth:`reset_world`) keeps episodes independent: PyBullet's solver warm starts and body
sleeping otherwise carry state from one episode into the next.
"""

from __future__ import annotations

import functools

import numpy as np
import pybullet
from pybullet_utils import bullet_client

from ...constants import GRAVITY
from ..backend import display_available
from ._quiet import quiet

__all__ = ["GRAVITY", "Simulator", "display_available"]

OBJECT_COLOUR = [0.47, 0.59, 0.78, 1]


class _Client(bullet_client.BulletClient):
    """PyBullet's client wrapper with each function bound once.

    ``BulletClient.__getattr__`` builds a new partial (after an ``inspect`` check) on every
    access: ~1.7 us a call, a third of the Python a fully stepped Tactile Regrasp step adds to
    its physics. Kept in the instance, a function is found before ``__getattr__`` runs. Not
    ``disconnect``, whose access marks the client disconnected.
    """

    def __getattr__(self, name):
        attribute = super().__getattr__(name)
        if name != "disconnect" and callable(attribute):
            self.__dict__[name] = attribute
        return attribute


class Simulator:
    """One PyBullet world.

    Parameters
    ----------
    dt : float
        Physics time step, s (default 1 ms).
    solver_iterations : int
        Constraint solver iterations per step.
    gui : bool
        Open a window (``render_mode="human"``) instead of the headless ``DIRECT`` mode.
    """

    def __init__(self, dt: float = 1e-3, solver_iterations: int = 50, gui: bool = False):
        if not (isinstance(dt, float | int) and 1e-5 <= dt <= 0.1):
            raise ValueError(f"dt must be a time step in [1e-5, 0.1] s, got {dt!r}")
        if not (isinstance(solver_iterations, int) and solver_iterations >= 1):
            raise ValueError(
                f"solver_iterations must be a positive integer, got {solver_iterations!r}"
            )
        self.dt = float(dt)
        self.solver_iterations = solver_iterations
        self.exact = False  # every solver iteration, whatever the residual (solve_exactly)
        if gui and not display_available():
            # PyBullet's GUI would abort the whole process without a display.
            raise ValueError(
                "render_mode='human' needs a display (DISPLAY is not set); use 'rgb_array'"
            )
        mode = pybullet.GUI if gui else pybullet.DIRECT
        with quiet():  # PyBullet prints argv[0]= on every connection
            self.client = _Client(connection_mode=mode)
        self.client_id: int = self.client._client  # the physics server this world talks to
        self.bodies: dict[str, int] = {}
        # (every n physics steps, callback(time)): lets a recorder take frames mid-episode
        self.frame_hook: tuple[int, object] | None = None
        self.reset_world()

    # --- lifecycle ------------------------------------------------------------------------------
    @property
    def connected(self) -> bool:
        """Whether the world's physics client is still connected."""
        return self.client is not None and self.client.isConnected()

    def _require(self):
        if not self.connected:
            raise RuntimeError("the simulator is closed")
        return self.client

    def reset_world(self) -> None:
        """Remove every body and restore gravity, time step and solver settings."""
        c = self._require()
        c.resetSimulation()
        c.setGravity(0.0, 0.0, -GRAVITY)
        c.setPhysicsEngineParameter(
            fixedTimeStep=self.dt,
            numSolverIterations=self.solver_iterations,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
        )
        if self.exact:
            c.setPhysicsEngineParameter(solverResidualThreshold=0.0)
        self.bodies = {}
        self.starts: dict[str, np.ndarray] = {}  # each body's position when it was added
        self.time = 0.0

    def solve_exactly(self) -> None:
        """Run every solver iteration each step, now and after every :meth:`reset_world`.

        PyBullet's solver stops once its residual falls below a threshold (1e-7 by default);
        under a sustained tangential load a light pad's friction then keeps a small slip
        velocity, and a held object creeps over its pads at a steady rate (measured on
        Tactile Regrasp: 16 um/s at 3 % of the friction limit). A zero threshold removes it,
        at the cost of all ``solver_iterations`` iterations every step.
        """
        self.exact = True
        self._require().setPhysicsEngineParameter(solverResidualThreshold=0.0)

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if self.client is not None:
            if self.client.isConnected():
                self.client.disconnect()
            self.client = None

    def __enter__(self) -> Simulator:
        """Return the world (closed at the block's end)."""
        return self

    def __exit__(self, *exc) -> None:
        """Close the world."""
        self.close()

    def __del__(self):  # a forgotten simulator must not leak its physics server
        """Close a forgotten world."""
        try:
            self.close()
        except Exception:
            pass

    # --- world ----------------------------------------------------------------------------------
    def add(self, name: str, body_id: int) -> int:
        """Register a body under a name (unique) and return its id."""
        if name in self.bodies:
            raise ValueError(f"a body named {name!r} already exists")
        self.bodies[name] = body_id
        c = self._require()
        c.changeDynamics(body_id, -1, activationState=pybullet.ACTIVATION_STATE_DISABLE_SLEEPING)
        self.starts[name] = np.array(c.getBasePositionAndOrientation(body_id)[0])
        return body_id

    def start_position(self, name: str) -> np.ndarray:
        """Return where a named body's base was when it was added to this world (m)."""
        return self.starts[name].copy()

    def add_ground(self, friction: float = 0.5) -> int:
        """Add the ground plane (``"ground"``) with a friction coefficient."""
        c = self._require()
        ground = c.createMultiBody(0.0, c.createCollisionShape(pybullet.GEOM_PLANE))
        c.changeDynamics(ground, -1, lateralFriction=friction)
        return self.add("ground", ground)

    def add_box(self, name: str, half_extents, mass: float, position, friction: float) -> int:
        """Add a box (``half_extents`` m, ``mass`` kg) at ``position`` with a friction."""
        c = self._require()
        shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=list(half_extents))
        visual = c.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=list(half_extents), rgbaColor=OBJECT_COLOUR
        )
        body = c.createMultiBody(mass, shape, visual, list(position))
        c.changeDynamics(
            body, -1, lateralFriction=friction, spinningFriction=0.0, rollingFriction=0.0
        )
        return self.add(name, body)

    def add_sphere(self, name: str, radius: float, mass: float, position, friction: float) -> int:
        """Add a sphere (``radius`` m, ``mass`` kg) at ``position`` with a friction."""
        c = self._require()
        shape = c.createCollisionShape(pybullet.GEOM_SPHERE, radius=radius)
        visual = c.createVisualShape(pybullet.GEOM_SPHERE, radius=radius, rgbaColor=OBJECT_COLOUR)
        body = c.createMultiBody(mass, shape, visual, list(position))
        c.changeDynamics(
            body, -1, lateralFriction=friction, spinningFriction=0.0, rollingFriction=0.0
        )
        return self.add(name, body)

    def add_post(self, name: str, half_extents, position) -> int:
        """Add a static box without a visual (a support, such as a pedestal) at ``position``."""
        c = self._require()
        shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=list(half_extents))
        return self.add(name, c.createMultiBody(0.0, shape, -1, list(position)))

    def build_gripper(self, palm_position, fingers, **options):
        """Build a gripper (see :func:`~visco_gym.sim.pybullet.gripper.build_gripper`)."""
        from .gripper import build_gripper

        return build_gripper(self, palm_position, fingers, **options)

    def pad_controller(self, gripper):
        """Return the control of a built gripper (:class:`.pads.PadController`)."""
        from .pads import PadController

        return PadController(self, gripper)

    def set_spinning_friction(self, body: int, link: int, value: float) -> None:
        """Set a link's torsional (spinning) friction; Bullet multiplies the two bodies'."""
        self._require().changeDynamics(body, link, spinningFriction=float(value))

    def only_touch(self, body: int, links, other: str) -> None:
        """Let the given links of ``body`` collide with body ``other`` only."""
        c = self._require()
        for name, other_id in self.bodies.items():
            if name != other and other_id != body:
                for link in links:
                    c.setCollisionFilterPair(other_id, body, -1, link, 0)

    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and orientation quaternion (x, y, z, w) of a body's base."""
        position, orientation = self._require().getBasePositionAndOrientation(self.bodies[name])
        return np.array(position), np.array(orientation)

    def push(self, name: str, force) -> None:
        """Apply a world-frame force (N) at a body's centre of mass for the next step."""
        c = self._require()
        body = self.bodies[name]
        position, _ = c.getBasePositionAndOrientation(body)
        c.applyExternalForce(body, -1, list(force), position, pybullet.WORLD_FRAME)

    def twist(self, name: str, torque) -> None:
        """Apply a world torque (N m) to a body's base for the next step.

        ``WORLD_FRAME`` is the world's for a base in this PyBullet (bullet3 #1949, fixed by
        #3950; ``tests/sim/test_simulator.py`` checks the axis on a turned body).
        """
        self._require().applyExternalTorque(
            self.bodies[name], -1, list(torque), pybullet.WORLD_FRAME
        )

    def base_motion_functions(self, name: str) -> tuple:
        """Return a body base's turn, spin and torque as bound calls, for per-step loops.

        Returns ``(orientation(), angular_velocity(), twist(torque))``: the base's quaternion
        (x, y, z, w) and angular velocity (rad/s, world) as tuples of floats, and
        :meth:`twist` of a list. PyBullet's module functions with the body and the client
        bound once (a per-call check, lookup and array would cost as much as the calls);
        valid while the world keeps the body.
        """
        self._require()
        body, cid, frame = self.bodies[name], self.client_id, pybullet.WORLD_FRAME
        pose = functools.partial(pybullet.getBasePositionAndOrientation, body, physicsClientId=cid)
        velocity = functools.partial(pybullet.getBaseVelocity, body, physicsClientId=cid)
        torque = pybullet.applyExternalTorque

        def orientation():
            return pose()[1]

        def angular_velocity():
            return velocity()[1]

        def twist(torque_xyz):
            torque(body, -1, torque_xyz, frame, physicsClientId=cid)

        return orientation, angular_velocity, twist

    def spin(self, name: str) -> np.ndarray:
        """Angular velocity (rad/s, world) of a body's base."""
        return np.array(self._require().getBaseVelocity(self.bodies[name])[1])

    def joint_position(self, body: int, joint: int) -> float:
        """Return a joint's position (m or rad)."""
        return self._require().getJointState(body, joint)[0]

    def set_joint(self, body: int, joint: int, position: float) -> None:
        """Put a joint at ``position`` (m or rad) at rest (a kinematic move)."""
        self._require().resetJointState(body, joint, float(position), 0.0)

    def link_positions(self, body: int, links) -> np.ndarray:
        """World positions (m) of the links' frames, shape (links, 3)."""
        states = self._require().getLinkStates(body, list(links))
        return np.array([state[4] for state in states])

    def body_position(self, body: int) -> np.ndarray:
        """World position (m) of a body's base, by id."""
        return np.array(self._require().getBasePositionAndOrientation(body)[0])

    def move_body(self, body: int, shift, turn_y: float = 0.0) -> None:
        """Move a body's base by ``shift`` (m, world), turn it by ``turn_y`` rad about +y; at rest.

        The turn composes with the body's orientation in the world frame.
        """
        c = self._require()
        position, orientation = c.getBasePositionAndOrientation(body)
        turn = pybullet.getQuaternionFromAxisAngle([0.0, 1.0, 0.0], float(turn_y))
        _, orientation = pybullet.multiplyTransforms([0, 0, 0], turn, [0, 0, 0], orientation)
        c.resetBasePositionAndOrientation(body, np.add(position, shift).tolist(), orientation)
        c.resetBaseVelocity(body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])

    def contacts(self, body: int, other: int, link: int) -> list[tuple]:
        """Contact points of ``body``'s link with ``other``'s base: ``(position, normal, force)``.

        ``position`` (m) on ``other``, ``normal`` the unit normal from ``other`` towards
        ``body``, ``force`` (N) the normal force.
        """
        points = self._require().getContactPoints(body, other, link, -1)
        return [(point[6], point[7], point[9]) for point in points]

    # --- time -----------------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Step the physics ``n`` times and advance :attr:`time`."""
        c = self._require()
        for _ in range(n):
            c.stepSimulation()
        self.time += n * self.dt

    def step_function(self):
        """One physics step as a bound no-argument call, for per-step loops (no clock update).

        PyBullet's module function with the client bound: the cheapest call it has.
        """
        return functools.partial(pybullet.stepSimulation, physicsClientId=self.client_id)

    # --- pictures -------------------------------------------------------------------------------
    def render_object(self, name: str = "gripper", **camera) -> np.ndarray:
        """:meth:`render` looking at a body's base (the world's origin if there is none)."""
        target = self.pose(name)[0] if name in self.bodies else np.zeros(3)
        return self.render(target=tuple(target), **camera)

    def render(
        self,
        width: int = 320,
        height: int = 240,
        target=(0.0, 0.0, 0.05),
        distance: float = 0.25,
        yaw: float = 15.0,
        pitch: float = -12.0,
        segmentation: bool = False,
    ):
        """Return an RGB frame (height, width, 3) from TinyRenderer: works without a display.

        ``segmentation``: return ``(frame, mask)`` as well, ``mask`` (height, width) PyBullet's
        segmentation (:meth:`pixels_of` counts a body's or a link's pixels in it).
        """
        c = self._require()
        view, projection = self._camera_matrices(width, height, target, distance, yaw, pitch)
        flags = pybullet.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX if segmentation else 0
        _, _, rgba, _, mask = c.getCameraImage(
            width, height, view, projection, renderer=pybullet.ER_TINY_RENDERER, flags=flags
        )
        frame = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3].copy()
        if segmentation:
            return frame, np.asarray(mask, dtype=np.int64).reshape(height, width)
        return frame

    def _camera_matrices(self, width, height, target, distance, yaw, pitch) -> tuple:
        c = self._require()
        view = c.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0.0, 2)
        return view, c.computeProjectionMatrixFOV(50.0, width / height, 0.01, 5.0)

    def project(
        self,
        points,
        width: int = 320,
        height: int = 240,
        target=(0.0, 0.0, 0.05),
        distance: float = 0.25,
        yaw: float = 15.0,
        pitch: float = -12.0,
    ) -> np.ndarray:
        """Return where world points (m, ``(n, 3)``) fall in :meth:`render`'s frame of this camera.

        ``(n, 2)`` pixel coordinates ``(column, row)``, row 0 at the top (they may lie outside
        the frame): PyBullet's view and projection matrices (column-major, OpenGL's clip space)
        applied to the points.
        """
        view, projection = self._camera_matrices(width, height, target, distance, yaw, pitch)
        to_clip = np.reshape(projection, (4, 4)).T @ np.reshape(view, (4, 4)).T
        points = np.atleast_2d(np.asarray(points, dtype=float))
        clip = np.concatenate([points, np.ones((len(points), 1))], axis=1) @ to_clip.T
        ndc = clip[:, :2] / clip[:, 3:4]
        return np.stack([(ndc[:, 0] + 1.0) * 0.5 * width, (1.0 - ndc[:, 1]) * 0.5 * height], 1)

    @staticmethod
    def pixels_of(mask: np.ndarray, body: int, link: int = -1) -> int:
        """Return how many pixels of a :meth:`render` segmentation show ``body``'s ``link``.

        PyBullet's code of a pixel is ``body + ((link + 1) << 24)`` (-1: the background).
        """
        return int(np.count_nonzero(mask == body + ((link + 1) << 24)))
