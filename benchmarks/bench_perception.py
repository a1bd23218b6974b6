"""Time of each part of one control step with `perception: yolo` at the default resolution, for
each detector runtime and precision and each GMC downscale, on the same closed-loop frames:
render (PyBullet camera, with and without the segmentation buffer, at the camera's size and at
half of it), detect (YOLOv8), track (BoT-SORT: GMC and the rest apart, + target lock) and act
(state (s1, s2) + PD). Detection to action = detect + track + act; the paper reports about
0.05 s on a desktop GPU (Section 4.2.2), issue 13's target is 15 ms on one thread.

    nice -n 10 python benchmarks/bench_perception.py [--weights results/detector/weights/best.pt]
        [--frames 100] [--threads 1] [--trajectory square]
        [--detectors torch openvino:fp32 openvino:bf16 openvino:fp16 onnx:fp32 onnx:int8]
        [--gmc 2 4 8] [--val]
        [--clock wall|cpu] [--json out.json]

The frames are those of PD flying the drone with the oracle's boxes (so every detector sees the
same frames). Each exported detector is made from --weights into a temporary folder by the
export job's own function (openvino:bf16 is the fp32 export computed with OpenVINO's bf16
precision hint, timed only; list it after openvino:fp32); --val also validates each on
results/dataset's val split (mAP50 and mAP50-95 beside the torch model's, the export job's
0.01 bar). The first detector is the
baseline the others are compared with; every number comes from this one run.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from vtd3.config import load_config
from vtd3.control.pd import PDController
from vtd3.perception.detector import evaluate_detector, load_detector
from vtd3.perception.export import (
    ExportedDetector,
    export_and_validate,
    export_detector,
    model_path,
)
from vtd3.perception.oracle import OraclePerception
from vtd3.perception.state import StateReference
from vtd3.perception.tracker import YoloDetector, YoloPerception
from vtd3.sim.camera import Frame
from vtd3.sim.flight import Flight
from vtd3.sim.trajectories import CarPath

ROOT = Path(__file__).resolve().parents[1]
WARM = 5  # untimed first calls (compilation, caches)
# --clock cpu: the process's CPU time, which leaves out the waits for a core shared with others.
CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}
clock = CLOCKS["wall"]


class Timed:
    """Wraps a callable and records the duration of each call."""

    def __init__(self, fn) -> None:
        self.fn, self.seconds = fn, []

    def __call__(self, *args):
        start = clock()
        out = self.fn(*args)
        self.seconds.append(clock() - start)
        return out


def ms(values, scale: float = 1e3) -> str:
    """Median and 90th percentile, in ms (seconds times `scale`; 1 for a ratio)."""
    values = scale * np.asarray(values)
    return f"{np.median(values):8.2f} {np.percentile(values, 90):7.2f}"


def closed_loop_frames(cfg, trajectory: str, frames: int) -> tuple[list[Frame], dict]:
    """PD with the oracle's boxes for `frames` control steps; the RGB frames, and each render
    variant's times (the same views, with and without the mask, full and half size)."""
    path = CarPath(cfg.trajectories[trajectory], cfg.vehicle)
    flight = Flight(cfg, cfg.trajectories[trajectory].walls)
    half = load_config({**cfg.raw, "camera": {**cfg.raw["camera"],
                                              "width": cfg.camera.width // 2,
                                              "height": cfg.camera.height // 2}})
    half_flight = Flight(half, cfg.trajectories[trajectory].walls)
    pd_ = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
    oracle = OraclePerception(flight.uid)
    size, small = f"{cfg.camera.width}x{cfg.camera.height}", f"{half.camera.width}x" \
        f"{half.camera.height}"
    times: dict[str, list[float]] = {f"render {size} rgb+seg": [], f"render {size} rgb": [],
                                     f"render {small} rgb+seg": [], f"render {small} rgb": []}
    out: list[Frame] = []
    try:
        flight.reset(path.pose, np.random.default_rng(0))
        reference = StateReference(cfg.camera.width / 2,
                                   flight.reference_area(path.pose(0.0), cfg.sim.desired_distance))
        for _ in range(frames + WARM):
            views = [(flight, True), (flight, False), (half_flight, True), (half_flight, False)]
            half_flight.world.drone.reset(flight.state().position, flight.yaw)
            half_flight.car_motion, half_flight.time = flight.car_motion, flight.time
            rendered = []
            for (which, seg), key in zip(views, times, strict=True):
                start = clock()
                rendered.append(which.render(segmentation=seg))
                times[key].append(clock() - start)
            full = rendered[0]
            assert np.array_equal(rendered[1].rgb, full.rgb), "the mask changed the RGB image"
            out.append(full)
            detection = oracle.observe(full)
            command = pd_.act(None if detection is None else reference.state(detection.box))
            flight.fly(float(command[0]), float(command[1]))
    finally:
        flight.close()
        half_flight.close()
    return out, {k: v[WARM:] for k, v in times.items()}


def make_detectors(args, cfg, tmp: Path) -> dict[str, object]:
    """Each --detectors entry as a callable; exported ones made from --weights in `tmp`."""
    out: dict[str, object] = {}
    index = pd.read_csv(ROOT / "results/dataset/index.csv") if args.val else None
    if args.val:
        args.metrics["torch"] = {"exported": evaluate_detector(
            args.weights, index, ROOT / "results/dataset", cfg.detector.imgsz, 1, 2, False)}
    for spec in args.detectors:
        runtime, _, precision = spec.partition(":")
        if runtime == "torch":
            out[spec] = YoloDetector(load_detector(args.weights), cfg.detector.imgsz,
                                     cfg.tracker.track_low_thresh, threads=args.threads)
            continue
        precision = precision or "fp32"
        if precision == "bf16":  # the fp32 weights, OpenVINO told to compute in bf16
            out[spec] = ExportedDetector(model_path(tmp, runtime, "fp32"), cfg.detector.imgsz,
                                         cfg.tracker.track_low_thresh, args.threads, "bf16")
            continue
        path = model_path(tmp, runtime, precision)
        if args.val:  # tolerance 1: measure every precision, also one the job would refuse
            args.metrics[spec] = export_and_validate(
                args.weights, path, runtime, precision, cfg.detector.imgsz, 2,
                args.metrics["torch"]["exported"], index, ROOT / "results/dataset", tolerance=1.0,
                per_scenario=False)
        else:
            export_detector(args.weights, path, runtime, precision, cfg.detector.imgsz,
                            ROOT / "results/dataset/data.yaml")
        out[spec] = ExportedDetector(path, cfg.detector.imgsz, cfg.tracker.track_low_thresh,
                                     threads=args.threads)
    return out


def run_perception(detector, params, frames: list[Frame], reference, pd_) -> dict:
    """Detect, track (GMC apart) and act on `frames`; the times of each part and the ids."""
    timed = Timed(detector)
    # The bare network: the runtime's own call on the letterbox of an exported detector (its
    # session is compiled on the first frame, so the wrap goes round what _compile returns).
    network = Timed(None)
    if hasattr(detector, "_compile"):
        compile_ = detector._compile
        detector._shape = None

        def timed_compile(shape):
            network.fn = compile_(shape)
            return network

        detector._compile = timed_compile
    perception = YoloPerception(timed, params)
    gmc = Timed(perception.tracker.gmc.apply)
    perception.tracker.gmc.apply = gmc
    observe, act, ids = [], [], set()
    for frame in frames:
        t0 = clock()
        detection = perception.observe(frame)
        t1 = clock()
        pd_.act(None if detection is None else reference.state(detection.box))
        t2 = clock()
        observe.append(t1 - t0)
        act.append(t2 - t1)
        if detection is not None:
            ids.add(detection.track_id)
    if hasattr(detector, "_compile"):
        detector._compile = compile_
    detect, g = np.array(timed.seconds[WARM:]), np.array(gmc.seconds[WARM:])
    track = np.array(observe[WARM:]) - detect
    to_action = detect + track + act[WARM:]
    parts = {"detect": detect, "track": track, "gmc": g, "track without gmc": track - g,
             "act": np.array(act[WARM:]), "detection to action": to_action}
    if network.seconds:
        net = np.array(network.seconds[WARM:])
        parts.update({"network": net, "detection to action / network": to_action / net})
    return {**parts, "ids": len(ids), "id_changes": perception.id_changes}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", type=Path, default=ROOT / "results/detector/weights/best.pt")
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--trajectory", default="square")
    parser.add_argument("--detectors", nargs="+",
                        default=["torch", "openvino:fp32", "openvino:fp16", "onnx:fp32"])
    parser.add_argument("--gmc", type=int, nargs="+", default=[2, 4, 8])
    parser.add_argument("--val", action="store_true")
    parser.add_argument("--clock", choices=list(CLOCKS), default="wall")
    parser.add_argument("--json", type=Path, help="write every median here too")
    args = parser.parse_args()
    global clock
    clock = CLOCKS[args.clock]
    args.metrics = {}
    torch.set_num_threads(args.threads)
    cfg = load_config(ROOT / "config/config.yaml")
    frames, render = closed_loop_frames(cfg, args.trajectory, args.frames)
    print(f"\n{args.frames} closed-loop frames ({args.trajectory}, PD + oracle), "
          f"detector imgsz {cfg.detector.imgsz}, {args.threads} thread(s), {args.clock} clock; "
          "machine shared: compare rows of this run only")
    print(f"{'render':<32} {'median ms':>9} {'p90 ms':>7}")
    for name, values in render.items():
        print(f"{name:<32} {ms(values)}")
    summary: dict[str, dict[str, float]] = {"render": {k: float(np.median(v)) for k, v in
                                                       render.items()}}
    with tempfile.TemporaryDirectory(prefix="vtd3_bench_") as tmp:
        detectors = make_detectors(args, cfg, Path(tmp))
        reference = StateReference(cfg.camera.width / 2, 1.0)
        pd_ = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
        rows = [(name, det, cfg.tracker.gmc_downscale) for name, det in detectors.items()]
        first = next(iter(detectors))
        rows += [(first, detectors[first], g) for g in args.gmc]
        print(f"\n{'detector':<16} {'gmc':>3} {'part':<30} {'median ms':>9} {'p90 ms':>7}")
        for name, det, downscale in rows:
            params = cfg.tracker.__class__(**{**cfg.tracker.__dict__, "gmc_downscale": downscale})
            parts = run_perception(det, params, frames, reference, pd_)
            key = f"{name} gmc{downscale}"
            summary[key] = {k: float(np.median(v)) for k, v in parts.items()
                            if isinstance(v, np.ndarray)}
            for part, values in parts.items():
                if isinstance(values, np.ndarray):
                    scale = 1.0 if "/" in part else 1e3
                    print(f"{name:<16} {downscale:>3} {part:<30} {ms(values, scale)}")
            print(f"{name:<16} {downscale:>3} {'target ids / id changes':<30} "
                  f"{parts['ids']:>9} {parts['id_changes']:>7}")
    if args.metrics:
        print(f"\n{'detector':<16} {'val mAP50':>9} {'mAP50-95':>9} (torch: same run)")
        for name, result in args.metrics.items():
            overall = result["exported"]["overall"]
            print(f"{name:<16} {overall['mAP50']:9.4f} {overall['mAP50-95']:9.4f}")
            summary.setdefault("val", {})[name] = overall
    if args.json:
        args.json.write_text(json.dumps(summary, indent=2, default=float) + "\n")


if __name__ == "__main__":
    main()
