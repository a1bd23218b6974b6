"""Time of each part of one control step with `perception: yolo` at the default resolution:
render (PyBullet camera), detect (YOLOv8 predict), track (BoT-SORT with GMC + target lock) and
act (state (s1, s2) + PD). Detection to action = detect + track + act; the paper reports about
0.05 s on a desktop GPU (Section 4.2.2), the target here is under 50 ms on the 2-core CPU.

    nice -n 10 python benchmarks/bench_perception.py [--weights results/detector/weights/best.pt]
        [--frames 200] [--threads 2] [--trajectory square]

Prints the median and 90th percentile of each part over the frames (PD flying the drone, so the
frames are those of a real closed loop).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from vtd3.config import load_config
from vtd3.control.pd import PDController
from vtd3.control.state import StateReference
from vtd3.perception.detector import load_detector
from vtd3.perception.tracker import YoloDetector, YoloPerception
from vtd3.sim.flight import Flight
from vtd3.sim.trajectories import CarPath

ROOT = Path(__file__).resolve().parents[1]


class Timed:
    """Wraps a callable and records the duration of each call."""

    def __init__(self, fn) -> None:
        self.fn, self.seconds = fn, []

    def __call__(self, *args):
        start = time.perf_counter()
        out = self.fn(*args)
        self.seconds.append(time.perf_counter() - start)
        return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", type=Path, default=ROOT / "results/detector/weights/best.pt")
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--trajectory", default="square")
    args = parser.parse_args()
    cfg = load_config(ROOT / "config/config.yaml")
    detector = Timed(YoloDetector(load_detector(args.weights), cfg.detector.imgsz,
                                  cfg.tracker.track_low_thresh, threads=args.threads))
    perception = YoloPerception(detector, cfg.tracker)
    pd = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
    path = CarPath(cfg.trajectories[args.trajectory], cfg.vehicle)
    flight = Flight(cfg, cfg.trajectories[args.trajectory].walls)
    parts: dict[str, list[float]] = {"render": [], "observe": [], "act": []}
    found = 0
    try:
        flight.reset(path.pose, np.random.default_rng(0))
        reference = StateReference(cfg.camera.width / 2,
                                   flight.reference_area(path.pose(0.0), cfg.sim.desired_distance))
        for _ in range(args.frames + 5):  # the first 5 warm the predictor up, untimed
            t0 = time.perf_counter()
            frame = flight.render()
            t1 = time.perf_counter()
            detection = perception.observe(frame)
            t2 = time.perf_counter()
            command = pd.act(None if detection is None else reference.state(detection.box))
            t3 = time.perf_counter()
            for name, seconds in zip(parts, (t1 - t0, t2 - t1, t3 - t2), strict=True):
                parts[name].append(seconds)
            found += detection is not None
            flight.fly(float(command[0]), float(command[1]))
    finally:
        flight.close()
    detect = np.array(detector.seconds[5:])
    times = {"render": np.array(parts["render"][5:]), "detect": detect,
             "track": np.array(parts["observe"][5:]) - detect, "act": np.array(parts["act"][5:])}
    times["detection to action"] = times["detect"] + times["track"] + times["act"]
    print(f"\n{args.frames} frames of {cfg.camera.width}x{cfg.camera.height} "
          f"({args.trajectory}, PD + yolo), detector imgsz {cfg.detector.imgsz}, "
          f"{args.threads} torch threads; car tracked in {found} of {args.frames + 5} frames")
    print(f"{'part':<20} {'median ms':>10} {'p90 ms':>8}")
    for name, values in times.items():
        print(f"{name:<20} {1e3 * np.median(values):10.1f} {1e3 * np.percentile(values, 90):8.1f}")


if __name__ == "__main__":
    main()
