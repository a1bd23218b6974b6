"""Car motion: three-phase segments of 16.5 s, 2 s turning stops, paths from config."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtd3.sim.trajectories import CarPath


@pytest.fixture
def square(cfg):
    return CarPath(cfg.trajectories["square"], cfg.vehicle)


def test_segment_covers_its_leg_in_16_5_s(cfg, square):
    assert square.duration == pytest.approx(4 * 16.5 + 3 * 2.0)
    end = square.pose(16.5)
    assert (end.x, end.y) == pytest.approx((80.0, 100.0))
    assert end.speed == pytest.approx(0.0, abs=1e-9)
    # Trapezoid: L = v (T - ta), so a 50 m leg cruises at 50 / 12.5 = 4 m/s.
    assert square.pose(8.0).speed == pytest.approx(50.0 / (16.5 - cfg.vehicle.accel_s))


def test_three_phases_accelerate_cruise_decelerate(cfg, square):
    ta = cfg.vehicle.accel_s
    t = np.linspace(0.0, 16.5, 331)
    v = np.array([square.pose(x).speed for x in t])
    accel = np.gradient(v, t)
    assert np.all(accel[(t > 0.2) & (t < ta - 0.2)] > 0.5)
    assert np.allclose(accel[(t > ta + 0.2) & (t < 16.5 - ta - 0.2)], 0.0, atol=1e-6)
    assert np.all(accel[(t > 16.5 - ta + 0.2) & (t < 16.3)] < -0.5)
    # Distance is the integral of speed.
    xs = np.array([square.pose(x).x for x in t])
    assert xs[-1] - xs[0] == pytest.approx(np.trapezoid(v, t), rel=1e-3)


def test_stops_two_seconds_and_turns_to_next_heading(square):
    during = [square.pose(16.5 + dt) for dt in (0.0, 1.0, 2.0)]
    assert all((p.x, p.y) == pytest.approx((80.0, 100.0)) for p in during)
    assert during[0].yaw == pytest.approx(0.0)
    assert during[1].yaw == pytest.approx(math.pi / 4)
    assert during[2].yaw == pytest.approx(math.pi / 2)
    assert square.pose(18.5 + 0.1).y > 100.0


def test_all_paths_start_at_the_paper_start_and_stay_below_6_m_s(cfg):
    for traj in cfg.trajectories.values():
        path = CarPath(traj, cfg.vehicle)
        start = path.pose(0.0)
        assert (start.x, start.y) == (30.0, 100.0)
        assert path.max_speed() < cfg.sim.max_speed
