"""The training fast path: projected boxes against the rendered mask, and the box-noise model."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from vtd3.perception.box_noise import (
    BoxNoise,
    BoxNoiseError,
    ErrorModel,
    box_errors,
    fit_box_noise,
    load_box_noise,
)
from vtd3.sim.camera import Box, mask_box
from vtd3.sim.flight import Flight, level_state
from vtd3.sim.trajectories import CarPose
from vtd3.sim.vehicle import car_points, car_to_world

PLACEMENTS = 100
MAX_EDGE_ERROR_PX = 1.0  # measured: every edge within one pixel over the 100 placements


@pytest.fixture(scope="module")
def flight(cfg):
    f = Flight(cfg)
    yield f
    f.close()


def test_projected_box_matches_the_mask_box_within_a_pixel(cfg, flight):
    """100 random placements of the training env's kind (30-80 m ahead, up to 70 % of the half
    view sideways, any heading) seen from around the flight altitude: every box edge of the
    projection lies within MAX_EDGE_ERROR_PX of the box of the car's rendered pixels."""
    rng = np.random.default_rng(0)
    camera, points = flight.world.camera, car_points(cfg.vehicle)
    half_fov = math.tan(math.radians(cfg.camera.hfov_deg) / 2)
    errors = []
    for _ in range(PLACEMENTS):
        distance = rng.uniform(30.0, 80.0)
        lateral = rng.uniform(-0.7, 0.7) * distance * half_fov
        car = CarPose(30.0 + lateral, 60.0 + distance, rng.uniform(-math.pi, math.pi), 0.0)
        view = level_state(np.array([30.0, 60.0, rng.uniform(3.5, 4.5)]), math.pi / 2)
        flight.world.vehicle.place(car)
        mask, _ = mask_box(camera.render(view, segmentation_only=True).seg, flight.uid)
        projected = camera.project(car_to_world(points, car), view)
        errors.append([projected.x1 - mask.x1, projected.y1 - mask.y1,
                       projected.x2 - mask.x2, projected.y2 - mask.y2])
    errors = np.abs(np.array(errors))
    assert errors.max() <= MAX_EDGE_ERROR_PX
    assert errors.mean() < 0.25  # most edges are exact


def test_projection_is_clipped_by_the_image_and_none_out_of_view(cfg, flight):
    camera, points = flight.world.camera, car_points(cfg.vehicle)
    view = level_state(np.array([30.0, 60.0, 4.0]), math.pi / 2)
    # Half out of the left edge: the box starts at column 0, like the mask's.
    edge = CarPose(30.0 - 40.0 * math.tan(math.radians(cfg.camera.hfov_deg) / 2), 100.0,
                   0.0, 0.0)
    flight.world.vehicle.place(edge)
    mask, _ = mask_box(camera.render(view, segmentation_only=True).seg, flight.uid)
    projected = camera.project(car_to_world(points, edge), view)
    assert projected.x1 == mask.x1 == 0.0
    assert projected.x2 == pytest.approx(mask.x2, abs=1.0)
    # Behind the camera, or far off to the side: not seen.
    assert camera.project(car_to_world(points, CarPose(30.0, 40.0, 0.0, 0.0)), view) is None
    assert camera.project(car_to_world(points, CarPose(130.0, 100.0, 0.0, 0.0)), view) is None


def synthetic_errors(n: int, rng: np.random.Generator, model: dict[str, ErrorModel]):
    widths = rng.uniform(10.0, 80.0, n)
    heights = widths * 0.6
    truths = [np.array([100.0, 100.0, 100.0 + w, 100.0 + h])
              for w, h in zip(widths, heights, strict=True)]
    found = []
    for t, w, h in zip(truths, widths, heights, strict=True):
        cx = (t[0] + t[2]) / 2 + model["cx"].bias * w + rng.normal(0, model["cx"].std(w))
        cy = (t[1] + t[3]) / 2 + model["cy"].bias * h + rng.normal(0, model["cy"].std(h))
        bw = w + model["w"].bias * w + rng.normal(0, model["w"].std(w))
        bh = h + model["h"].bias * h + rng.normal(0, model["h"].std(h))
        found.append([np.array([cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2])])
    return box_errors(truths, found)


def test_fit_recovers_a_known_noise_model():
    true = {"cx": ErrorModel(0.0, 0.5, 0.02), "cy": ErrorModel(0.01, 0.3, 0.01),
            "w": ErrorModel(0.05, 0.8, 0.03), "h": ErrorModel(-0.02, 0.4, 0.02)}
    fitted = fit_box_noise(synthetic_errors(4000, np.random.default_rng(1), true))
    assert fitted.samples == 4000 and fitted.miss_rate == 0.0
    for q, model in true.items():
        got = fitted.errors[q]
        assert got.bias == pytest.approx(model.bias, abs=0.005)
        for size in (15.0, 60.0):
            assert got.std(size) == pytest.approx(model.std(size), rel=0.1)


def test_perturbed_boxes_have_the_model_spread_and_a_round_trip_keeps_it(tmp_path):
    noise = BoxNoise({"cx": ErrorModel(0.0, 1.0, 0.0), "cy": ErrorModel(0.0, 0.5, 0.0),
                      "w": ErrorModel(0.1, 0.0, 0.05), "h": ErrorModel(0.0, 0.0, 0.0)},
                     miss_rate=0.05, samples=30)
    noise.save(tmp_path / "noise.json")
    again = load_box_noise(tmp_path / "noise.json")
    assert again == noise
    rng = np.random.default_rng(2)
    box = Box(100.0, 50.0, 140.0, 70.0)  # 40 x 20 px
    draws = [again.perturb(box, rng) for _ in range(4000)]
    centres = np.array([b.center_x for b in draws])
    widths = np.array([b.x2 - b.x1 for b in draws])
    assert centres.std() == pytest.approx(1.0, rel=0.08)
    assert widths.mean() == pytest.approx(44.0, abs=0.1)  # bias 10 % of the width
    assert widths.std() == pytest.approx(2.0, rel=0.08)  # 0.05 x 40 px
    assert np.allclose([b.y2 - b.y1 for b in draws], 20.0)


def test_a_corrupt_or_missing_noise_file_names_itself(tmp_path):
    bad = tmp_path / "box_noise.json"
    bad.write_text(json.dumps({"errors": {"cx": {}}}))
    with pytest.raises(BoxNoiseError, match="box_noise.json"):
        load_box_noise(bad)
    with pytest.raises(BoxNoiseError, match="missing.json"):
        load_box_noise(tmp_path / "missing.json")
    fine = {"bias": 0.0, "alpha": 0.5, "beta": 0.01}
    for broken, match in (({**fine, "alpha": float("nan")}, "finite"),
                          ({**fine, "beta": -0.1}, "alpha, beta >= 0")):
        bad.write_text(json.dumps({"errors": {"cx": broken, "cy": fine, "w": fine, "h": fine},
                                   "miss_rate": 0.0, "samples": 13}))
        with pytest.raises(BoxNoiseError, match=match):
            load_box_noise(bad)


def test_fit_refuses_a_detector_that_found_almost_nothing():
    errors = pd.DataFrame({"size_w": [20.0] * 5, "size_h": [10.0] * 5,
                           "matched": [True, False, False, False, False],
                           **{f"e_{q}": [0.1, np.nan, np.nan, np.nan, np.nan]
                              for q in ("cx", "cy", "w", "h")}})
    with pytest.raises(BoxNoiseError, match="matched 1 of 5"):
        fit_box_noise(errors)
