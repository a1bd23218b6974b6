"""The rendered dataset: labels are the segmentation boxes of the visible pixels, the scenarios
come in equal shares with the occlusion they promise, the split is seeded and stratified."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import config_with

from vtd3.perception.dataset import (
    EMPTY,
    INDEX_COLUMNS,
    SCENARIOS,
    DatasetRenderer,
    read_label,
    render_dataset,
    scenario_plan,
    yolo_label,
)
from vtd3.sim.camera import Box, mask_box
from vtd3.sim.flight import level_state

W, H = 320, 180


@pytest.fixture(scope="module")
def tiny_cfg():
    return config_with(camera={"width": W, "height": H},
                       dataset={"images": 27, "empty_fraction": 0.1, "seed": 3})


@pytest.fixture(scope="module")
def tiny_set(tiny_cfg, tmp_path_factory):
    out = tmp_path_factory.mktemp("dataset")
    return out, render_dataset(tiny_cfg, out, progress=False)


def test_layout_and_index(tiny_cfg, tiny_set):
    out, index = tiny_set
    assert list(index.columns) == INDEX_COLUMNS
    assert len(index) == 27
    data = yaml.safe_load((out / "data.yaml").read_text())
    assert data == {"train": "images/train", "val": "images/val", "names": {0: "car"}}
    assert pd.read_csv(out / "index.csv").shape == index.shape
    for image in index["image"]:
        assert (out / image).is_file()
    assert not list(out.glob(".staging*"))  # nothing half-written is left behind


def test_labels_are_the_mask_boxes_of_the_visible_car(tiny_cfg, tiny_set):
    out, index = tiny_set
    for row in index.itertuples():
        label = out / row.image.replace("images/", "labels/").replace(".png", ".txt")
        box = read_label(label, W, H)
        if row.scenario == EMPTY:
            assert box is None and math.isnan(row.bbox_x1)
            continue
        # The label file and the index carry the same box, to a thousandth of a pixel.
        np.testing.assert_allclose([box.x1, box.y1, box.x2, box.y2],
                                   [row.bbox_x1, row.bbox_y1, row.bbox_x2, row.bbox_y2], atol=1e-3)
        assert 0 < row.bbox_x1 < row.bbox_x2 <= W and 0 < row.bbox_y1 < row.bbox_y2 <= H


def test_a_fresh_world_renders_the_labelled_box(tiny_cfg):
    """Re-render each shot's segmentation in a new world: the box of the car's pixels there is
    exactly the label (so labels follow the mask, never a guess)."""
    renderer = DatasetRenderer(tiny_cfg, np.random.default_rng(5))
    try:
        shots = [renderer.shot(s) for s in (*SCENARIOS, *SCENARIOS)]
    finally:
        renderer.close()
    check = DatasetRenderer(tiny_cfg, np.random.default_rng(0))
    try:
        for shot, rendered in shots:
            check._place(shot, wall=True)
            seg = check.camera.render(level_state(shot.eye, check.yaw),
                                      segmentation_only=True).seg
            box, _ = mask_box(seg, check.world.vehicle.uid)
            assert box == rendered.box
            assert yolo_label(box, W, H).startswith("0 ")
            again = read_label_text(yolo_label(box, W, H))
            np.testing.assert_allclose(again, [box.x1, box.y1, box.x2, box.y2], atol=2e-3)
    finally:
        check.close()


def read_label_text(text: str) -> list[float]:
    cx, cy, w, h = (float(t) for t in text.split()[1:])
    return [(cx - w / 2) * W, (cy - h / 2) * H, (cx + w / 2) * W, (cy + h / 2) * H]


def test_scenarios_hide_what_they_say(tiny_cfg, tiny_set):
    _, index = tiny_set
    low, high = tiny_cfg.dataset.occluded_visible
    counts = index["scenario"].value_counts()
    assert counts[EMPTY] == round(0.1 * 27)
    assert sorted(counts[list(SCENARIOS)]) == [8, 8, 8]  # 24 car images in equal shares
    occluded = index[index["scenario"].isin(["front_occluded", "rear_occluded"])]
    assert occluded["visible_fraction"].between(low, high).all()
    unoccluded = index[index["scenario"] == "unoccluded"]
    assert (unoccluded["visible_fraction"] >= 0.999).all()
    cars = index[index["scenario"] != EMPTY]
    assert cars["distance_m"].between(*tiny_cfg.dataset.distance_m).all()
    assert index["altitude_m"].between(*tiny_cfg.dataset.altitude_m).all()


def _column(renderer: DatasetRenderer, shot, point_xy: np.ndarray, height: float) -> float:
    """Pinhole image column of a world point seen from the shot's camera."""
    eye, forward, up = renderer.camera.axes(level_state(shot.eye, renderer.yaw))
    right = np.cross(forward, up)
    rel = np.array([*point_xy, height]) - eye
    return renderer.camera.width / 2 + renderer.camera.focal_px * (rel @ right) / (rel @ forward)


@pytest.mark.parametrize("scenario", ["front_occluded", "rear_occluded"])
def test_the_wall_hides_the_named_half(tiny_cfg, scenario):
    """front_occluded leaves the rear in view and the other way round: the visible box lies on
    the side of the car's rear (front) end in the image."""
    renderer = DatasetRenderer(tiny_cfg, np.random.default_rng(11))
    try:
        for _ in range(6):
            shot, rendered = renderer.shot(scenario)
            car = np.array([shot.car.x, shot.car.y])
            axis = np.array([math.cos(shot.car.yaw), math.sin(shot.car.yaw)])
            half = tiny_cfg.vehicle.length / 2
            front = _column(renderer, shot, car + half * axis, 0.5)
            rear = _column(renderer, shot, car - half * axis, 0.5)
            seen = rendered.box.center_x
            kept = rear if scenario == "front_occluded" else front
            hidden = front if scenario == "front_occluded" else rear
            assert abs(seen - kept) < abs(seen - hidden)
    finally:
        renderer.close()


def test_split_is_seeded_and_stratified(tiny_cfg):
    params = tiny_cfg.dataset
    a = scenario_plan(params, np.random.default_rng(1))
    assert a == scenario_plan(params, np.random.default_rng(1))
    assert a != scenario_plan(params, np.random.default_rng(2))
    scenarios, splits = a
    table = pd.DataFrame({"scenario": scenarios, "split": splits})
    val = table[table["split"] == "val"]["scenario"].value_counts()
    for s in SCENARIOS:  # round(10 % of 8) = 1 of each scenario in val
        assert val[s] == 1


def test_same_seed_same_images(tiny_cfg, tmp_path):
    small = config_with(camera={"width": W, "height": H}, dataset={"images": 10, "seed": 3})
    a = render_dataset(small, tmp_path / "a", progress=False)
    b = render_dataset(small, tmp_path / "b", progress=False)
    pd.testing.assert_frame_equal(a, b)
    first = a["image"][0]
    assert (tmp_path / "a" / first).read_bytes() == (tmp_path / "b" / first).read_bytes()


def test_empty_label_round_trip(tmp_path):
    assert yolo_label(None, W, H) == ""
    (tmp_path / "x.txt").write_text(yolo_label(Box(10, 20, 30, 41), W, H))
    box = read_label(tmp_path / "x.txt", W, H)
    np.testing.assert_allclose([box.x1, box.y1, box.x2, box.y2], [10, 20, 30, 41], atol=1e-3)

