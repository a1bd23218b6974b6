"""Camera: pinhole geometry of the rendered box, gimbal vs body mount, the state reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import config_with

from vtd3.sim.camera import mask_box
from vtd3.sim.flight import Flight, level_state
from vtd3.sim.trajectories import CarPose


@pytest.fixture(scope="module")
def flight(cfg):
    f = Flight(cfg)
    yield f
    f.close()


@pytest.mark.parametrize(("heading", "length_seen"), [(0.0, 4.5), (math.pi / 2, 1.8)])
def test_reference_area_matches_the_pinhole_model(cfg, flight, heading, length_seen):
    """S_des of a car 40 m ahead: side view (heading +x) or rear view (heading +y)."""
    area = flight.reference_area(CarPose(30.0, 100.0, heading, 0.0), 40.0)
    f = flight.world.camera.focal_px
    expected = (length_seen * f / 40.0) * (cfg.vehicle.height * f / 40.0)
    assert area == pytest.approx(expected, rel=0.25)


def test_box_moves_right_when_the_car_moves_plus_x(flight):
    xs = []
    for dx in (-5.0, 0.0, 5.0):
        flight.world.vehicle.place(CarPose(30.0 + dx, 100.0, math.pi / 2, 0.0))
        frame = flight.world.camera.render(level_state(np.array([30.0, 60.0, 4.0]), math.pi / 2),
                                           segmentation_only=True)
        box, _ = mask_box(frame.seg, flight.uid)
        xs.append(box.center_x)
    f = flight.world.camera.focal_px
    assert xs[0] < xs[1] < xs[2]
    assert xs[1] == pytest.approx(flight.world.camera.width / 2, abs=2)
    assert xs[2] - xs[1] == pytest.approx(5.0 * f / 40.0, rel=0.1)


def test_gimbal_ignores_attitude_and_body_mount_follows_it(cfg):
    tilted = level_state(np.array([30.0, 60.0, 4.0]), math.pi / 2)
    pitch = math.radians(20)  # nose down about body y
    Ry = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0],
                   [-math.sin(pitch), 0, math.cos(pitch)]])
    tilted = tilted._replace(rotation=tuple(map(tuple, np.array(tilted.rotation) @ Ry)))
    level = level_state(np.array([30.0, 60.0, 4.0]), math.pi / 2)
    for mount, moves in (("gimbal", False), ("body", True)):
        f = Flight(config_with(camera={"mount": mount}))
        try:
            _, fwd_level, _ = f.world.camera.axes(level)
            _, fwd_tilted, _ = f.world.camera.axes(tilted)
        finally:
            f.close()
        assert fwd_level == pytest.approx([0.0, math.cos(math.radians(-5)),
                                           math.sin(math.radians(-5))], abs=1e-9)
        angle = math.degrees(math.acos(np.clip(fwd_level @ fwd_tilted, -1, 1)))
        assert angle == pytest.approx(20.0 if moves else 0.0, abs=1e-6)


@pytest.mark.parametrize("seed", range(6))
def test_reference_area_does_not_depend_on_the_start_jitter(cfg, seed):
    """The drone's own body, jittered up to 0.6 m, must never hide the car from the ideal eye."""
    f = Flight(cfg)
    try:
        car = CarPose(30.0, 100.0, 0.0, 0.0)
        f.reset(lambda t: car, np.random.default_rng(seed))
        before = f.state()
        area = f.reference_area(car, 40.0)
        after = f.state()
    finally:
        f.close()
    focal = f.world.camera.focal_px
    assert area == pytest.approx((4.5 * focal / 40) * (1.5 * focal / 40), rel=0.25)
    np.testing.assert_array_equal(before.position, after.position)
    np.testing.assert_array_equal(before.velocity, after.velocity)


def test_shadows_are_off_unless_asked_and_darken_the_ground_when_on(cfg):
    """camera.shadows reaches TinyRenderer: on, the car's shadow darkens pixels of the ground
    beside it; off (the default) the frame is the one the study renders."""
    state = level_state(np.array([30.0, 80.0, 4.0]), math.pi / 2)
    frames = {}
    for shadows in (False, True):
        f = Flight(config_with(camera={"shadows": shadows}))
        try:
            f.world.vehicle.place(CarPose(30.0, 100.0, 0.0, 0.0))
            frames[shadows] = f.world.camera.render(state).rgb.astype(int)
        finally:
            f.close()
    assert cfg.camera.shadows is False
    darker = frames[False].sum(axis=2) - frames[True].sum(axis=2)
    assert (darker > 30).sum() > 50  # a car-sized patch of shade
    assert (darker < -30).sum() == 0  # a shadow never brightens
