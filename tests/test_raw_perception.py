"""`perception: yolo_raw`, YOLOv8 without BoT-SORT: each frame's target is that frame's
highest-confidence box at or above tracker.track_high_thresh, exactly as the detector gave it,
and nothing carries over from one frame to the next.

The detector is faked: it plays back fixed rows (x1, y1, x2, y2, confidence, class) as the
ultralytics `Boxes` a real one returns (tracker.boxes), so the tests need no trained model."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import config_with

from vtd3.loop.evaluation import make_perception
from vtd3.perception.detector import import_ultralytics
from vtd3.perception.raw import UNTRACKED, RawYoloPerception
from vtd3.perception.tracker import YoloDetector, boxes
from vtd3.sim.flight import Flight
from vtd3.sim.trajectories import CarPath

SHAPE = (180, 320)
CAR = (100.0, 80.0, 130.0, 95.0, 0.80)
NEAR = (150.0, 82.0, 180.0, 97.0, 0.60)
FAR = (10.0, 10.0, 40.0, 25.0, 0.95)
WEAK = (101.0, 81.0, 131.0, 96.0, 0.20)  # the car, scored below track_high_thresh (0.25)


class Playback:
    """A detector that returns the next frame's rows whatever the frame; counts its calls."""

    def __init__(self, frames: list[list[tuple[float, ...]]]) -> None:
        self.frames, self.calls = iter(frames), 0

    def __call__(self, frame):
        self.calls += 1
        rows = [[*b, 0] for b in next(self.frames)]
        return boxes(np.array(rows), SHAPE)


# Frame by frame: the best of three boxes, the car alone, nothing, the car too weak, the car
# beside a weaker one, then another car scoring above it (BoT-SORT's lock would keep the car).
OTHER = (150.0, 82.0, 180.0, 97.0, 0.90)
PLAN = [[CAR, NEAR, FAR], [CAR], [], [WEAK], [CAR, NEAR], [OTHER, CAR]]
EXPECTED = [FAR, CAR, None, None, CAR, OTHER]


def seen(detection):
    return None if detection is None else (detection.box, detection.confidence)


def assert_is(got, want):
    """`got` (box, confidence) is the row `want` as the detector gave it, to float32 precision:
    no Kalman filter, no smoothing."""
    if want is None:
        assert got is None
        return
    box, confidence = got
    assert (box.x1, box.y1, box.x2, box.y2) == pytest.approx(want[:4], abs=1e-4)
    assert confidence == pytest.approx(want[4], abs=1e-6)


def test_each_frame_gives_its_top_confidence_box_unchanged(small_cfg):
    perception = RawYoloPerception(Playback(PLAN), small_cfg.tracker.track_high_thresh)
    out = [perception.observe(None) for _ in PLAN]
    for detection, want in zip(out, EXPECTED, strict=True):
        assert_is(seen(detection), want)
    assert {d.track_id for d in out if d is not None} == {UNTRACKED} == {0}
    assert perception.renders and not perception.reads_segmentation


def test_no_memory_across_frames(small_cfg):
    """Every frame's answer is the one a fresh perception gives that frame alone, in any
    order: no track, no lock, no filter state carries over."""
    thresh = small_cfg.tracker.track_high_thresh
    long_lived = RawYoloPerception(Playback(PLAN[::-1]), thresh)
    in_reverse = [seen(long_lived.observe(None)) for _ in PLAN]
    alone = [seen(RawYoloPerception(Playback([frame]), thresh).observe(None))
             for frame in PLAN[::-1]]
    assert in_reverse == alone
    for got, want in zip(in_reverse, EXPECTED[::-1], strict=True):
        assert_is(got, want)
    # A missed frame is not bridged, and the car is back the frame it is detected again.
    replay = RawYoloPerception(Playback([[CAR], [], [CAR]]), thresh)
    assert [replay.observe(None) is not None for _ in range(3)] == [True, False, True]


def test_threshold_is_inclusive_and_checked():
    exactly = RawYoloPerception(Playback([[(*CAR[:4], 0.25)]]), 0.25)
    assert exactly.observe(None).confidence == pytest.approx(0.25)
    with pytest.raises(ValueError, match="1.5"):
        RawYoloPerception(Playback([]), 1.5)


def test_make_perception_builds_yolo_raw_on_the_configured_detector(tmp_path):
    """The real path (make_perception -> YoloDetector -> predict) with an untrained YOLOv8n
    saved as weights: the threshold is BoT-SORT's first-association score, and an untrained
    model scores no box above it on a rendered frame."""
    import_ultralytics()
    from ultralytics import YOLO

    cfg = config_with(camera={"width": 320, "height": 180},
                      detector={"runtime": "torch", "precision": "fp32"})
    weights = tmp_path / "untrained.pt"
    YOLO("yolov8n.yaml").save(weights)
    factory = make_perception(cfg, "yolo_raw", {"weights": weights})
    perception = factory(None)
    assert isinstance(perception, RawYoloPerception)
    assert isinstance(perception.detector, YoloDetector)
    assert perception.min_confidence == cfg.tracker.track_high_thresh == 0.25
    assert factory(None).detector is perception.detector  # one model per job
    flight = Flight(cfg)
    try:
        flight.reset(CarPath(cfg.trajectories["square"], cfg.vehicle).pose)
        frame = flight.render()
    finally:
        flight.close()
    assert [perception.observe(frame) for _ in range(2)] == [None, None]
    with pytest.raises(ValueError, match="'yolo_raw' needs inputs\\['weights'\\]"):
        make_perception(cfg, "yolo_raw", {})
    with pytest.raises(ValueError, match="oracle, yolo, yolo_raw"):
        make_perception(cfg, "raw", {})
