"""BoT-SORT in the control loop: one id while the car is in view, "no target" when it is hidden
or when the detector finds nothing, and the documented target-lock rule.

The id tests feed BoT-SORT the car's true boxes (from the segmentation mask) on real rendered
frames, so they exercise ultralytics' tracker, its motion compensation and our lock without a
trained detector; the trained detector in the loop is measured by the rollouts (docs/study.md)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import config_with

from vtd3.loop.evaluation import make_controller, make_perception
from vtd3.loop.rollout import run_rollout
from vtd3.perception.detector import WeightsError, import_ultralytics
from vtd3.perception.tracker import YoloDetector, YoloPerception, boxes, tracker_args
from vtd3.sim.camera import Box, Frame, mask_box
from vtd3.sim.flight import Flight
from vtd3.sim.trajectories import CarPath


class MaskDetector:
    """Boxes of the car's visible pixels at a fixed confidence: a perfect detector. Records
    each frame's true box so a test can compare the tracked box with it."""

    def __init__(self, uid: int, confidence: float = 0.9) -> None:
        self.uid, self.confidence = uid, confidence
        self.truth: list[Box | None] = []

    def __call__(self, frame: Frame):
        box, pixels = mask_box(frame.seg, self.uid)
        box = box if pixels >= 4 else None
        self.truth.append(box)
        rows = [] if box is None else [[box.x1, box.y1, box.x2, box.y2, self.confidence, 0]]
        return boxes(np.array(rows), frame.seg.shape)


def iou(a: Box, b: Box) -> float:
    w = min(a.x2, b.x2) - max(a.x1, b.x1)
    h = min(a.y2, b.y2) - max(a.y1, b.y1)
    inter = max(w, 0) * max(h, 0)
    return inter / (a.area + b.area - inter)


def tracked_rollout(cfg, trajectory: str) -> tuple[pd.DataFrame, YoloPerception, MaskDetector]:
    made = {}

    def factory(flight: Flight) -> YoloPerception:
        made["detector"] = MaskDetector(flight.uid)
        made["perception"] = YoloPerception(made["detector"], cfg.tracker)
        return made["perception"]

    log = run_rollout(cfg, trajectory, make_controller(cfg, "pd", {}), factory, 0, progress=False)
    return log, made["perception"], made["detector"]


@pytest.fixture(scope="module")
def square(small_cfg):
    return tracked_rollout(small_cfg, "square")


@pytest.fixture(scope="module")
def square_wave(small_cfg):
    return tracked_rollout(small_cfg, "square_wave")


def test_one_id_for_a_whole_unoccluded_flight(square):
    """At 320 x 180 the car is 12 px high, and at a corner BoT-SORT may miss one step's match
    (the lost track is found again under its id); the id itself never changes."""
    log, perception, _ = square
    assert log["detected"].mean() > 0.98
    assert set(log.loc[log["detected"], "track_id"]) == {1}
    assert perception.id_changes == 0


def test_the_tracked_box_is_the_car(square, small_cfg):
    log, _, detector = square
    steps = log.iloc[::3]  # one row per control step carries that step's detection
    truth = detector.truth[: len(steps)]
    overlaps = [iou(Box(r.bbox_x1, r.bbox_y1, r.bbox_x2, r.bbox_y2), t)
                for r, t in zip(steps.itertuples(), truth, strict=True) if r.detected]
    assert np.median(overlaps) > 0.85 and min(overlaps) > 0.5


def test_hidden_car_is_no_target_and_ids_hold_between_walls(square_wave):
    log, perception, _ = square_wave
    hidden = log["visible_fraction"] == 0
    assert hidden.any()  # the walls do hide the car
    assert not log.loc[hidden, "detected"].any()
    assert (log.loc[~log["detected"], "track_id"] == -1).all()
    # Runs of consecutive detected rows: inside each, the id never changes.
    run = (log["detected"] != log["detected"].shift()).cumsum()
    for _, rows in log[log["detected"]].groupby(run[log["detected"]]):
        assert rows["track_id"].nunique() == 1
    # The car comes back after each of the three walls, and is tracked to the end.
    assert log["detected"].tail(30).all()
    assert 1 <= perception.id_changes <= 3
    assert log.loc[log["detected"], "track_id"].nunique() == perception.id_changes + 1


def _frame(small_cfg) -> Frame:
    path = CarPath(small_cfg.trajectories["square"], small_cfg.vehicle)
    flight = Flight(small_cfg)
    try:
        flight.reset(path.pose)
        return flight.render()
    finally:
        flight.close()


def test_a_detector_that_finds_nothing_gives_no_target(small_cfg):
    frame = _frame(small_cfg)
    perception = YoloPerception(lambda f: boxes(np.empty((0, 6)), f.seg.shape), small_cfg.tracker)
    assert all(perception.observe(frame) is None for _ in range(5))
    assert perception.tracker.tracked_stracks == []


def test_an_untrained_yolo_in_the_loop_gives_no_target(tmp_path):
    """The real detector path (make_perception -> YoloDetector -> predict -> BoT-SORT) with a
    freshly built YOLOv8n saved as a weights file: it scores nothing above 0.1. (The exported
    detector's path: tests/test_export.py.)"""
    import_ultralytics()
    from ultralytics import YOLO

    torch_cfg = config_with(camera={"width": 320, "height": 180},
                            detector={"runtime": "torch", "precision": "fp32"})
    weights = tmp_path / "untrained.pt"
    YOLO("yolov8n.yaml").save(weights)
    factory = make_perception(torch_cfg, "yolo", {"weights": weights})
    perception = factory(None)
    assert isinstance(perception.detector, YoloDetector)
    frame = _frame(torch_cfg)
    assert [perception.observe(frame) for _ in range(3)] == [None, None, None]


def test_yolo_perception_needs_its_weights(small_cfg, tmp_path):
    with pytest.raises(ValueError, match="weights"):
        make_perception(small_cfg, "yolo", {})
    missing = tmp_path / "best.pt"
    with pytest.raises(WeightsError, match=str(missing)):
        make_perception(small_cfg, "yolo", {"weights": missing})


class Script:
    """A detector that plays back a list of boxes per frame."""

    def __init__(self, frames: list[list[tuple[float, float, float, float, float]]]) -> None:
        self.frames = iter(frames)

    def __call__(self, frame: Frame):
        rows = [[*b[:4], b[4], 0] for b in next(self.frames)]
        return boxes(np.array(rows), frame.seg.shape)


def test_target_lock_rule(small_cfg):
    """Lock the best track; keep it while it is tracked whatever else appears; when it is gone,
    re-lock onto the track nearest its last position, and stay there."""
    frame = _frame(small_cfg)
    car = (100, 80, 130, 95, 0.8)
    near, far = (150, 82, 180, 97, 0.6), (10, 10, 40, 25, 0.95)
    plan = ([[car]] * 3 + [[car, near, far]] * 3 + [[near, far]] * 3
            + [[car, near, far]] * 3)
    perception = YoloPerception(Script(plan), small_cfg.tracker)
    seen = [perception.observe(frame) for _ in plan]
    ids = [d.track_id for d in seen]
    assert ids[:6] == [1] * 6  # the car, locked from the first frame, kept beside the others
    assert seen[6].box.x1 == pytest.approx(150, abs=1)  # the nearest of the two others
    assert len(set(ids[6:])) == 1 and ids[6] != 1  # and kept when the car comes back
    assert perception.id_changes == 1


def test_reset_forgets_tracks_and_ids(small_cfg):
    frame = _frame(small_cfg)
    car = (100, 80, 130, 95, 0.8)
    perception = YoloPerception(Script([[car]] * 6), small_cfg.tracker)
    first = [perception.observe(frame).track_id for _ in range(3)]
    perception.reset()
    again = [perception.observe(frame).track_id for _ in range(3)]
    assert first == again == [1, 1, 1]


def test_tracker_settings_come_from_the_config(small_cfg):
    args = tracker_args(small_cfg.tracker)
    assert args.tracker_type == "botsort" and args.with_reid is False
    assert args.gmc_method == small_cfg.tracker.gmc_method == "sparseOptFlow"
    assert args.track_buffer == small_cfg.tracker.track_buffer
    assert 0 < args.proximity_thresh < 1  # the rest from ultralytics' botsort.yaml


@pytest.mark.parametrize("downscale", [2, 4])
def test_gmc_runs_at_the_configured_downscale(small_cfg, downscale):
    """BOTSORT alone builds its GMC at 2; tracker.gmc_downscale replaces it. A frame shifted
    by 8 px right and 4 px down is estimated as that shift, in full-frame pixels, either way."""
    import dataclasses

    params = dataclasses.replace(small_cfg.tracker, gmc_downscale=downscale)
    perception = YoloPerception(lambda f: boxes(np.empty((0, 6)), f.seg.shape), params)
    gmc = perception.tracker.gmc
    assert gmc.downscale == downscale and gmc.method == "sparseOptFlow"
    rgb = _frame(small_cfg).rgb
    shifted = np.roll(rgb, (4, 8), axis=(0, 1))
    gmc.apply(np.ascontiguousarray(rgb[..., ::-1]))
    H = gmc.apply(np.ascontiguousarray(shifted[..., ::-1]))
    assert H[0, 2] == pytest.approx(8, abs=1.0) and H[1, 2] == pytest.approx(4, abs=1.0)
