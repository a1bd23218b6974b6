"""The two held-out trajectories of config.yaml: drivable and followable (the config's physics
checks), what their comments say they are (a closed 10-gon; the seeded polyline drawn again
from its stated seed and generator), and a wall beside the polyline that hides the car once."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from conftest import config_with

from vtd3.analysis.pd_search import random_path
from vtd3.config import ConfigError
from vtd3.config.checks import CAR_SPEED_FRACTION, segment_box_distance
from vtd3.loop.evaluation import make_controller, make_perception
from vtd3.loop.rollout import run_rollout
from vtd3.sim.trajectories import CarPath


def legs(waypoints) -> np.ndarray:
    return np.array([math.dist(a, b) for a, b in itertools.pairwise(waypoints)])


def test_heldout_are_configured_and_never_evaluated(cfg):
    assert cfg.heldout == ("circle", "polyline")
    assert not set(cfg.heldout) & set(cfg.evaluate)
    # Every controller of the study flies them, the paper's TD3 included.
    assert {"pd", "td3", "td3_paper"} <= set(cfg.controllers)


@pytest.mark.parametrize("name", ["circle", "polyline"])
def test_heldout_legs_are_within_the_drones_speed(cfg, name):
    path = CarPath(cfg.trajectories[name], cfg.vehicle)
    # The car's top speed stays safely under the drone's 6 m/s (config.checks' 95 %).
    assert path.max_speed() < CAR_SPEED_FRACTION * cfg.sim.max_speed
    assert path.max_speed() == pytest.approx(
        legs(cfg.trajectories[name].waypoints).max() / (cfg.vehicle.segment_s
                                                        - cfg.vehicle.accel_s))


def test_circle_is_a_closed_ten_gon_of_short_legs(cfg):
    points = np.array(cfg.trajectories["circle"].waypoints)
    assert tuple(points[0]) == tuple(points[-1]) == (30.0, 100.0)
    lengths = legs(points)
    assert len(lengths) == 10
    np.testing.assert_allclose(lengths, 2 * 60 * math.sin(math.pi / 10), atol=0.1)
    np.testing.assert_allclose(np.hypot(*(points - (78.0, 136.0)).T), 60.0, atol=0.06)
    # Shorter than every leg of the paper's four (40 to 58 m): 2.97 m/s at cruise.
    assert lengths.max() < 40.0
    headings = np.arctan2(*np.diff(points, axis=0)[:, ::-1].T)
    turns = np.degrees((np.diff(headings) + math.pi) % (2 * math.pi) - math.pi)
    np.testing.assert_allclose(turns, -36.0, atol=0.3)  # clockwise, 36 deg a corner


def test_polyline_is_the_stated_seeded_draw_with_unequal_legs(cfg):
    drawn = random_path(np.random.default_rng(0), (30.0, 100.0), legs=4, leg_length=(25.0, 65.0),
                        max_turn_deg=120.0, heading_deg=(0.0, 90.0))
    np.testing.assert_allclose(np.array(cfg.trajectories["polyline"].waypoints),
                               np.array(drawn), atol=0.05)
    lengths = legs(drawn)
    assert lengths.max() / lengths.min() > 2.0  # 62 m against 26 m


def test_polyline_wall_stands_beside_the_path_on_the_drones_side(cfg):
    trajectory = cfg.trajectories["polyline"]
    [wall] = trajectory.walls
    lo = (wall.x - wall.width / 2, wall.y - wall.thickness / 2)
    hi = (wall.x + wall.width / 2, wall.y + wall.thickness / 2)
    gaps = [segment_box_distance(a, b, lo, hi)
            for a, b in itertools.pairwise(trajectory.waypoints)]
    # Off the car's path (config.checks needs half the car's width) but near it: within 5 m.
    assert cfg.vehicle.width / 2 < min(gaps) < 5.0
    # Below (in -y) the third leg it faces, so between the car and the drone 40 m behind.
    (x0, y0), (x1, y1) = trajectory.waypoints[2], trajectory.waypoints[3]
    assert x0 < wall.x < x1
    assert wall.y < y0 + (wall.x - x0) * (y1 - y0) / (x1 - x0) - 3.0


def test_a_wall_on_the_polylines_path_is_refused():
    with pytest.raises(ConfigError, match="trajectories/polyline/walls/0.*stands on the car's"):
        config_with(trajectories={"polyline": {
            "waypoints": [[30, 100], [49.3, 130.1], [64.8, 109.7], [121.7, 133.1], [158, 173.3]],
            "walls": [{"x": 93, "y": 121.4}]}})


def test_the_polyline_wall_hides_the_car_once_and_pd_finds_it_again(small_cfg):
    log = run_rollout(small_cfg, "polyline", make_controller(small_cfg, "pd", {}),
                      make_perception(small_cfg, "oracle", {}), seed=0, progress=False)
    hidden = (log["visible_fraction"] < 0.5).to_numpy().astype(int)
    starts = np.flatnonzero(np.diff(hidden) == 1) + 1
    ends = np.flatnonzero(np.diff(hidden) == -1) + 1
    assert len(starts) == len(ends) == 1
    wall = small_cfg.trajectories["polyline"].walls[0]
    assert abs(log["vehicle_x"].iloc[starts[0]:ends[0]].mean() - wall.x) < wall.width
    assert (ends[0] - starts[0]) * small_cfg.sim.log_period_s > 0.5
    # Seen again after the wall, to the end.
    assert log["detected"].iloc[ends[0] + 10:].astype(bool).all()
