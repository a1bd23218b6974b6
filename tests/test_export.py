"""The exported detector (issue 13): made offline (every socket refused and none tried, int8
calibration included), run by ExportedDetector, it finds on 20 rendered frames the boxes the
torch model finds (same number, IoU >= 0.95 each), and the export job refuses an export whose
val metrics moved; the config names a bad runtime / precision pair.

Two detectors: a one-epoch YOLOv8n trained in a fixture (always; it detects no car yet, so its
boxes are compared at a confidence floor put in the widest gap of the torch model's scores, where
a rounding difference cannot move a box across it) and the study's trained detector, where
results/detector/weights/best.pt exists (it finds the car in each frame at the configured floor).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, config_with
from test_detector import block_network

from vtd3.config import ConfigError
from vtd3.loop.evaluation import make_perception
from vtd3.perception.dataset import render_dataset
from vtd3.perception.detector import (
    WeightsError,
    evaluate_detector,
    load_detector,
    train_detector,
)
from vtd3.perception.export import (
    ExportAccuracyError,
    ExportedDetector,
    export_and_validate,
    export_detector,
    has_vnni,
    model_path,
    suppress,
)
from vtd3.perception.raw import RawYoloPerception
from vtd3.perception.tracker import YoloDetector, YoloPerception
from vtd3.sim.camera import Frame
from vtd3.sim.flight import Flight
from vtd3.sim.trajectories import CarPath

STUDY_WEIGHTS = ROOT / "results" / "detector" / "weights" / "best.pt"
FRAMES = 20


@pytest.fixture(scope="module")
def tiny(tiny_cfg, tmp_path_factory):
    """A one-epoch detector, its dataset and the torch model's val metrics."""
    data = tmp_path_factory.mktemp("dataset")
    index = render_dataset(tiny_cfg, data, progress=False)
    out = tmp_path_factory.mktemp("detector")
    train_detector(tiny_cfg.detector, data, index, out)
    weights = out / "weights" / "best.pt"
    metrics = evaluate_detector(weights, index, data, 160, 8, 2)
    return weights, data, index, metrics


@pytest.fixture(scope="module")
def offline_exports(tiny, tmp_path_factory):
    """The export job's function (OpenVINO fp32 + validation) and the two int8 exports (ONNX
    Runtime's and OpenVINO's through nncf, both calibrating on images), with every socket
    refused."""
    weights, data, index, metrics = tiny
    root = tmp_path_factory.mktemp("export")
    with pytest.MonkeyPatch.context() as mp:
        attempts = block_network(mp)
        result = export_and_validate(weights, model_path(root, "openvino", "fp32"), "openvino",
                                     "fp32", 160, 2, metrics, index, data)
        int8 = export_detector(weights, model_path(root, "onnx", "int8"), "onnx", "int8", 160,
                               data / "data.yaml")
        openvino_int8 = export_detector(weights, model_path(root, "openvino", "int8"), "openvino",
                                        "int8", 160, data / "data.yaml")
    onnx = export_detector(weights, model_path(root, "onnx", "fp32"), "onnx", "fp32", 160)
    return root, result, (int8, openvino_int8), onnx, attempts


def closed_loop_frames(cfg, count: int) -> list[Frame]:
    """`count` frames of the car driving off on the square trajectory, the drone hovering."""
    path = CarPath(cfg.trajectories["square"], cfg.vehicle)
    flight = Flight(cfg)
    try:
        flight.reset(path.pose)
        frames = []
        for _ in range(count):
            frames.append(flight.render())
            flight.fly(0.0, 0.0)
        return frames
    finally:
        flight.close()


def box_iou(a: np.ndarray, b: np.ndarray) -> float:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    inter = max(w, 0.0) * max(h, 0.0)
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def assert_same_boxes(torch_boxes: list[np.ndarray], exported: list[np.ndarray]) -> None:
    """Frame by frame: as many boxes, and each torch box matched one to one by an exported box
    with IoU >= 0.95."""
    for k, (a, b) in enumerate(zip(torch_boxes, exported, strict=True)):
        assert len(a) == len(b), f"frame {k}: torch {len(a)} boxes, exported {len(b)}"
        free = list(range(len(b)))
        for box in a:
            ious = [box_iou(box, b[j]) for j in free]
            best = int(np.argmax(ious))
            assert ious[best] >= 0.95, f"frame {k}: best IoU {ious[best]:.3f}"
            free.pop(best)


def gap_floor(scores: np.ndarray, fewest: int, most: int) -> float:
    """A confidence floor in the widest (by ratio) gap between the sorted scores that keeps
    `fewest` to `most` boxes. The one-epoch model's boxes overlap at the frame's edges; with
    many a frame (14, on an AMD host) NMS met a pair near its IoU threshold, where the runtimes'
    rounding decided it, so the floor keeps about one or two a frame."""
    s = np.sort(scores)[::-1]
    ratios = s[fewest - 1:most] / s[fewest:most + 1]
    i = fewest - 1 + int(np.argmax(ratios))
    return float(np.sqrt(s[i] * s[i + 1]))


def test_export_runs_offline(offline_exports):
    root, result, int8, onnx, attempts = offline_exports
    assert attempts == []  # not only refused: never tried
    xml = model_path(root, "openvino", "fp32")
    assert xml.is_file() and xml.with_suffix(".bin").stat().st_size > 1_000_000
    assert (xml.parent / "metadata.yaml").is_file()
    onnx_int8, openvino_int8 = int8
    assert onnx_int8.is_file() and onnx.is_file()
    assert onnx_int8.stat().st_size < 0.5 * onnx.stat().st_size  # int8 weights: a quarter, about
    assert openvino_int8.is_file()
    assert (openvino_int8.with_suffix(".bin").stat().st_size
            < 0.5 * xml.with_suffix(".bin").stat().st_size)


def test_export_metrics_beside_torch(offline_exports, tiny):
    _, result, *_ = offline_exports
    metrics = tiny[3]
    assert result["torch"]["overall"] == metrics["overall"]
    assert set(result["exported"]) == set(metrics)
    for key in ("mAP50", "mAP50-95"):
        assert result["difference"][key] == pytest.approx(
            result["exported"]["overall"][key] - metrics["overall"][key])
        assert abs(result["difference"][key]) <= 0.01


def test_export_that_moved_the_metrics_is_refused(tiny, tmp_path):
    weights, data, index, metrics = tiny
    claimed = {**metrics, "overall": {**metrics["overall"], "mAP50-95": 0.9}}
    with pytest.raises(ExportAccuracyError, match=r"moved val mAP50-95 by -0\.\d+ .* more than"):
        export_and_validate(weights, model_path(tmp_path, "onnx", "fp32"), "onnx", "fp32", 160,
                            2, claimed, index, data)


def run(detector, frames: list[Frame]) -> list[np.ndarray]:
    return [detector(frame).xyxy.copy() for frame in frames]


@pytest.mark.parametrize("runtime", ["openvino", "onnx"])
def test_one_epoch_detector_exported_finds_the_torch_boxes(offline_exports, tiny, tiny_cfg,
                                                           runtime):
    root, _, _, onnx, _ = offline_exports
    weights = tiny[0]
    frames = closed_loop_frames(tiny_cfg, FRAMES)
    scores = np.concatenate([YoloDetector(load_detector(weights), 160, 1e-4, threads=1)(f).conf
                             for f in frames])
    floor = gap_floor(scores, FRAMES, 2 * FRAMES)
    torch_boxes = run(YoloDetector(load_detector(weights), 160, floor, threads=1), frames)
    path = model_path(root, runtime, "fp32")
    # fp32 compute: OpenVINO's default on a CPU with bf16 units is bf16, whose rounding can move
    # this untrained detector's near-floor scores across the gap (the export job's val measures
    # what the default computes; this test is about the export path itself).
    precision = {"inference_precision": "f32"} if runtime == "openvino" else {}
    exported = run(ExportedDetector(path, 160, floor, threads=1, **precision), frames)
    assert sum(len(b) for b in torch_boxes) >= FRAMES
    assert_same_boxes(torch_boxes, exported)


@pytest.fixture(scope="module")
def study_reference(cfg):
    """The study's detector, once for both tests below: 20 closed-loop frames and best.pt's
    boxes on them."""
    if not STUDY_WEIGHTS.is_file():
        pytest.skip(f"the study's detector {STUDY_WEIGHTS} is not built (the one-epoch fixture "
                    "test above covers the export in a fresh clone)")
    frames = closed_loop_frames(cfg, FRAMES)
    torch_boxes = run(YoloDetector(load_detector(STUDY_WEIGHTS), cfg.detector.imgsz,
                                   cfg.tracker.track_low_thresh, threads=1), frames)
    assert sum(len(b) > 0 for b in torch_boxes) >= FRAMES - 2  # the car, nearly every frame
    return frames, torch_boxes


def assert_finds_the_study_cars(cfg, study_reference, path: Path) -> None:
    frames, torch_boxes = study_reference
    exported = run(ExportedDetector(path, cfg.detector.imgsz, cfg.tracker.track_low_thresh,
                                    threads=1), frames)
    assert_same_boxes(torch_boxes, exported)


def test_study_detector_exported_finds_the_same_cars(cfg, study_reference, tmp_path):
    path = export_detector(STUDY_WEIGHTS, model_path(tmp_path, "openvino", "fp32"), "openvino",
                           "fp32", cfg.detector.imgsz)
    assert_finds_the_study_cars(cfg, study_reference, path)


def test_study_export_finds_the_same_cars(cfg, study_reference):
    """The export the study's rollouts run (the configured runtime and precision, int8 in
    config/config.yaml), as the export job made it: the same cars as best.pt, IoU >= 0.95."""
    path = model_path(ROOT / "results" / "detector" / "export", cfg.detector.runtime,
                      cfg.detector.precision)
    if not path.is_file():
        pytest.skip(f"the study's detector export {path} is not built")
    assert_finds_the_study_cars(cfg, study_reference, path)


def test_make_perception_runs_the_configured_runtime(offline_exports, tiny_cfg):
    root, *_ = offline_exports
    factory = make_perception(tiny_cfg, "yolo", {"weights": model_path(root, "openvino", "fp32")})
    perception = factory(None)
    assert isinstance(perception, YoloPerception)
    assert isinstance(perception.detector, ExportedDetector)
    assert perception.reads_segmentation is False
    # The tracker's ablation runs the same exported detector, without BoT-SORT.
    raw = make_perception(tiny_cfg, "yolo_raw",
                          {"weights": model_path(root, "openvino", "fp32")})(None)
    assert isinstance(raw, RawYoloPerception) and isinstance(raw.detector, ExportedDetector)
    with pytest.raises(WeightsError, match="not found"):
        make_perception(tiny_cfg, "yolo", {"weights": root / "missing.onnx"})


@pytest.mark.parametrize("classes", [1, 3])
def test_suppress_keeps_the_boxes_ultralytics_keeps(classes):
    """`suppress` against ultralytics' torch non_max_suppression on raw heads full of
    overlapping boxes: the same rows, in the same order, to float precision."""
    import torch
    from ultralytics.utils.nms import non_max_suppression

    rng = np.random.default_rng(classes)
    for _ in range(20):
        anchors = 800
        centres = rng.uniform(0, 300, (2, 6))[:, rng.integers(0, 6, anchors)]  # 6 clusters
        xy = centres + rng.normal(0, 4, (2, anchors))
        wh = rng.uniform(8, 40, (2, anchors))
        raw = np.concatenate([xy, wh, rng.uniform(0, 1, (classes, anchors)) ** 3])[None]
        raw = raw.astype(np.float32)
        ours = suppress(raw, 0.1)
        theirs = non_max_suppression(torch.from_numpy(raw), 0.1, 0.7, max_det=300)[0].numpy()
        assert 1 < len(ours) < (raw[0, 4:].max(0) > 0.1).sum()  # suppressed some, kept some
        np.testing.assert_allclose(ours, theirs, rtol=1e-6, atol=1e-4)
    assert suppress(np.zeros((1, 5, 50), np.float32), 0.1).shape == (0, 6)


@pytest.mark.parametrize(("flags", "vnni"), [
    ("fpu sse2 avx2 fma avx512f avx512bw", False),  # AVX-512 without VNNI saturates
    ("fpu sse2 avx2 avx512f avx512_vnni avx512_bf16", True),
    ("fpu sse2 avx2 avx_vnni", True),
    ("fpu sse2 avx2 amx_bf16 amx_int8 amx_tile", True),
])
def test_vnni_is_read_from_the_cpu_flags(tmp_path, flags, vnni):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text(f"processor\t: 0\nmodel name\t: X\nflags\t\t: {flags}\n\n"
                       f"processor\t: 1\nflags\t\t: {flags}\n")
    assert has_vnni(cpuinfo) is vnni
    assert has_vnni(tmp_path / "missing") is False


def test_torch_runtime_takes_fp32_only():
    with pytest.raises(ConfigError, match="detector/precision"):
        config_with(detector={"runtime": "torch", "precision": "int8"})
    # The study's int8 with torch is refused too: a user who runs best.pt says fp32.
    with pytest.raises(ConfigError, match="detector/precision"):
        config_with(detector={"runtime": "torch"})
    torch_fp32 = config_with(detector={"runtime": "torch", "precision": "fp32"})
    assert torch_fp32.detector.runtime == "torch"
    with pytest.raises(ConfigError, match="detector/runtime"):
        config_with(detector={"runtime": "tensorrt"})


def test_render_without_the_mask_same_pixels(small_cfg):
    path = CarPath(small_cfg.trajectories["square"], small_cfg.vehicle)
    flight = Flight(small_cfg)
    try:
        flight.reset(path.pose)
        full, rgb_only = flight.render(), flight.render(segmentation=False)
    finally:
        flight.close()
    assert np.array_equal(full.rgb, rgb_only.rgb)
    assert full.seg.shape == (180, 320) and (full.seg == flight.uid).any()
    assert rgb_only.seg.size == 0
