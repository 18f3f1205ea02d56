"""The PyBullet layer: client ownership, the pad spring law, headless frames."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from visco_gym.sim import FingerSpec, PadController, Simulator, build_gripper
from visco_gym.sim.simulator import GRAVITY


def test_simulators_own_independent_clients():
    a, b = Simulator(), Simulator()
    try:
        assert a.client._client != b.client._client
        a.add_box("box", (0.02, 0.02, 0.02), 0.1, (0, 0, 0.02), 0.5)
        assert a.client.getNumBodies() == 1 and b.client.getNumBodies() == 0
        a.close()
        assert not a.connected and b.connected
        with pytest.raises(RuntimeError, match="the simulator is closed"):
            a.step()
        a.close()  # idempotent
    finally:
        b.close()


def test_close_disconnects_and_context_manager():
    with Simulator() as sim:
        client_id = sim.client._client
        assert pybullet.getConnectionInfo(client_id)["isConnected"] == 1
    assert pybullet.getConnectionInfo(client_id)["isConnected"] == 0


def test_bad_settings_are_value_errors():
    with pytest.raises(ValueError, match="dt must be a time step in"):
        Simulator(dt=0.0)
    with pytest.raises(ValueError, match="solver_iterations must be a positive integer, got 0"):
        Simulator(solver_iterations=0)


def _hold(k_n, k_t, k_m, force=6.0, mass=0.2, steps=2500):
    """Grasp a box with two pads of constant stiffness, lift it and hold it."""
    w = 0.03
    with Simulator(dt=1e-3) as sim:
        sim.add_ground()
        sim.add_box("object", (w, 0.03, 0.05), mass, (0, 0, 0.05), 0.8)
        gripper = build_gripper(
            sim,
            (0, 0, 0.05),
            [FingerSpec((w + 0.01, 0, 0), (-1, 0, 0)), FingerSpec((-w - 0.01, 0, 0), (1, 0, 0))],
            pad_radius=0.1,  # sphere caps: one contact point each, a determinate load split
        )
        sim.only_touch(gripper.body, gripper.pad_links, "object")
        control = PadController(sim.client, gripper, damping_ratio=0.7)
        stiffness = np.array([[k_n, k_t, k_m]] * 2)
        for step in range(steps):
            control.hold_lift(0.0 if step < 800 else min(0.03, (step - 800) * 5e-5))
            q, _ = control.apply(stiffness, [force, force])
            sim.step()
        return q, sim.pose("object")[0]


def test_pad_springs_carry_the_weight_with_the_model_stiffness():
    """Held object: each pad deflects tangentially by (m g / 2) / K_t and normally by F / K_n."""
    k_n, k_t, k_m, force, mass = 8000.0, 3000.0, 0.5, 6.0, 0.2
    q, position = _hold(k_n, k_t, k_m, force, mass)
    assert position[2] > 0.07  # lifted
    tangential = np.hypot(q[:, 1], q[:, 2])
    assert np.allclose(tangential, mass * GRAVITY / 2 / k_t, rtol=0.05)
    assert np.allclose(np.abs(q[:, 0]), force / k_n, rtol=0.05)


def test_softer_pads_let_the_object_sink_more():
    _, stiff = _hold(8000.0, 3000.0, 0.5)
    _, soft = _hold(8000.0, 1500.0, 0.5)
    assert soft[2] < stiff[2] - 2e-4  # the extra sag is about m g / 2 (1/1500 - 1/3000) = 0.33 mm


def test_rgb_frames_headless():
    with Simulator() as sim:
        sim.add_ground()
        sim.add_box("object", (0.03, 0.03, 0.05), 0.2, (0, 0, 0.05), 0.8)
        frame = sim.render(160, 120)
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not a blank image


def _turned_ball(sim):
    """Add a sphere turned 0.5 rad about ``x``; return ``(mass, radius, torque, steps)``."""
    mass, radius = 0.1, 0.03
    sim.add_sphere("ball", radius, mass, (0.0, 0.0, 1.0), 0.5)
    sim.client.resetBasePositionAndOrientation(
        sim.bodies["ball"], [0.0, 0.0, 1.0], pybullet.getQuaternionFromEuler([0.5, 0.0, 0.0])
    )
    return mass, radius, 1e-3, 10


def test_a_world_torque_spins_a_turned_body_about_the_world_axis():
    """``twist`` is a world-frame torque even on a body turned away from the world's axes
    (PyBullet swapped the base's frames before bullet3 #3950): a torque about ``y`` on a
    sphere turned 0.5 rad about ``x`` gives ``I dw/dt = tau`` about the world's ``y``, which
    ``spin`` reads."""
    with Simulator() as sim:
        mass, radius, torque, steps = _turned_ball(sim)
        for _ in range(steps):
            sim.twist("ball", [0.0, torque, 0.0])
            sim.step()
        expected = torque * steps * sim.dt / (0.4 * mass * radius**2)
        # within PyBullet's default angular damping (0.04 per s: 2e-4 here)
        assert sim.spin("ball") == pytest.approx([0.0, expected, 0.0], abs=1e-3 * expected)


def test_the_bound_motion_functions_twist_and_read_as_the_methods_do():
    """``base_motion_functions`` (what a per-step loop binds once): the same world torque
    gives ``I dw/dt = tau`` about the world's ``y`` on the turned sphere, the angular velocity
    it reads is ``spin``'s and the quaternion ``pose``'s, bitwise."""
    with Simulator() as sim:
        mass, radius, torque, steps = _turned_ball(sim)
        orientation, angular_velocity, twist = sim.base_motion_functions("ball")
        for _ in range(steps):
            twist([0.0, torque, 0.0])
            sim.step()
        expected = torque * steps * sim.dt / (0.4 * mass * radius**2)
        assert angular_velocity() == pytest.approx((0.0, expected, 0.0), abs=1e-3 * expected)
        assert list(angular_velocity()) == sim.spin("ball").tolist()
        assert list(orientation()) == sim.pose("ball")[1].tolist()
        assert orientation() != pybullet.getQuaternionFromEuler([0.5, 0.0, 0.0])  # it turned
        sim.close()
        with pytest.raises(RuntimeError, match="the simulator is closed"):
            sim.base_motion_functions("ball")


def _axis_angle(axis, angle):
    """Quaternion (x, y, z, w) of a turn ``angle`` about the unit ``axis``."""
    return [*(np.sin(angle / 2) * np.asarray(axis, dtype=float)), np.cos(angle / 2)]


def _compose(a, b):
    """Hamilton product ``a * b`` of quaternions (x, y, z, w): ``b`` first, then ``a``."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]


def test_turn_about_y_reads_the_turn_in_the_grasp_plane():
    """The y part of a relative rotation: a turn about y reads as itself (either sign, from a
    reference turned about another axis too), a turn about x or z reads as none, and a
    quaternion's sign does not matter."""
    from visco_gym.sim.episode import turn_about_y

    reference = _compose(_axis_angle([0, 1, 0], 0.3), _axis_angle([1, 0, 0], 0.2))
    for angle in (-0.2, 1e-4, 0.5):
        now = _compose(_axis_angle([0, 1, 0], angle), reference)
        assert turn_about_y(reference, now) == pytest.approx(angle, abs=1e-12)
        assert turn_about_y(reference, [-v for v in now]) == pytest.approx(angle, abs=1e-12)
    for axis in ([1, 0, 0], [0, 0, 1]):
        assert turn_about_y([0, 0, 0, 1], _axis_angle(axis, 0.4)) == pytest.approx(0.0, abs=1e-15)
