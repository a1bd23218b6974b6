"""The F450 flown by the PX4-style cascade: hover, velocity step response, tilt limit."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from vtd3.sim.flight import Flight
from vtd3.sim.trajectories import CarPose


def fly(cfg, seconds: float, vx: float = 0.0, vy: float = 0.0):
    """Fly a constant velocity setpoint from a hover at the start; states every physics step."""
    flight = Flight(cfg)
    try:
        flight.reset(lambda t: CarPose(30.0, 100.0, 0.0, 0.0))
        flight.px4.set_velocity(vx, vy)
        drone, states = flight.world.drone, []
        for _ in range(round(seconds * cfg.sim.physics_hz)):
            s = drone.state()
            states.append(s)
            drone.command(flight.px4.update(s))
            flight.world.step(s)
        return states, flight.px4
    finally:
        flight.close()


def test_state_reads_pybullet_in_the_body_frame(cfg):
    """The float state the cascade reads: body rates are R^T omega, Euler angles PyBullet's."""
    flight = Flight(cfg)
    try:
        flight.reset(lambda t: CarPose(30.0, 100.0, 0.0, 0.0))
        quad = flight.world.drone
        orn = p.getQuaternionFromEuler([0.2, -0.3, 1.1])
        p.resetBasePositionAndOrientation(quad.uid, [1.0, 2.0, 3.0], orn, flight.world.client)
        p.resetBaseVelocity(quad.uid, [0.5, -0.4, 0.3], [0.7, -1.2, 2.1], flight.world.client)
        s = quad.state()
        R = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        np.testing.assert_allclose(s.rotation, R, atol=1e-12)
        np.testing.assert_allclose(s.rates, R.T @ np.array([0.7, -1.2, 2.1]), atol=1e-12)
        np.testing.assert_allclose(s.euler, [0.2, -0.3, 1.1], atol=1e-6)
        assert s.quaternion == pytest.approx((orn[3], *orn[:3]))
        assert s.tilt == pytest.approx(math.acos(R[2, 2]))
    finally:
        flight.close()


def test_airframe_is_an_f450(cfg):
    flight = Flight(cfg)
    try:
        quad = flight.world.drone
        assert quad.thrust_to_weight == pytest.approx(2.0, abs=0.05)
        assert 2 * cfg.drone.arm_length == pytest.approx(0.45)
        assert 0.03 <= cfg.drone.motor_time_constant <= 0.05
    finally:
        flight.close()


def test_hover_holds_altitude_within_2cm_for_10s(cfg):
    states, _ = fly(cfg, 10.0)
    z = np.array([s.position[2] for s in states])
    xy = np.array([s.position[:2] for s in states])
    assert np.max(np.abs(z - 4.0)) < 0.02
    assert np.max(np.linalg.norm(xy - xy[0], axis=1)) < 0.05


@pytest.mark.parametrize("axis", [0, 1])
def test_velocity_step_to_6_m_s(cfg, axis):
    cmd = [0.0, 0.0]
    cmd[axis] = 6.0
    states, _ = fly(cfg, 6.0, *cmd)
    t = np.arange(len(states)) / cfg.sim.physics_hz
    v = np.array([s.velocity[axis] for s in states])
    z = np.array([s.position[2] for s in states])
    t90 = t[np.argmax(v >= 0.9 * 6.0)]
    assert v.max() >= 5.4, "never reached 90 % of 6 m/s"
    assert t90 < 2.5
    assert (v.max() - 6.0) / 6.0 < 0.15
    assert np.max(np.abs(z - 4.0)) < 0.5
    assert abs(v[-1] - 6.0) < 0.2, "does not settle near 6 m/s"
    tilt_max = max(math.degrees(s.tilt) for s in states)
    assert tilt_max <= cfg.px4.MPC_TILTMAX_AIR


def test_tilt_setpoint_is_limited_on_a_hard_reversal(cfg):
    """Reversing from +6 to -6 m/s asks for far more than 45 deg; the cascade caps it."""
    flight = Flight(cfg)
    try:
        flight.reset(lambda t: CarPose(30.0, 100.0, 0.0, 0.0))
        tilts, sp_tilts = [], []
        for vx, seconds in ((6.0, 4.0), (-6.0, 4.0)):
            flight.px4.set_velocity(vx, 0.0)
            for _ in range(round(seconds * cfg.sim.physics_hz)):
                s = flight.world.drone.state()
                flight.world.drone.command(flight.px4.update(s))
                flight.world.step(s)
                tilts.append(math.degrees(s.tilt))
                sp_tilts.append(math.degrees(flight.px4.tilt_setpoint))
        assert max(sp_tilts) == pytest.approx(cfg.px4.MPC_TILTMAX_AIR, abs=0.01)
        assert max(tilts) <= cfg.px4.MPC_TILTMAX_AIR + 1.0
        assert flight.world.drone.state().velocity[0] == pytest.approx(-6.0, abs=0.2)
    finally:
        flight.close()
