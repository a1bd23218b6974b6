"""What a rollout job's time is made of: its start (imports, the detector's compilation, the
world), and each control step of the real loop (vtd3.loop.rollout.control_steps, as the rollout
job drains it) split into render, detection to action (of it the bare network) and physics.

    OMP_NUM_THREADS=1 taskset -c 0 python benchmarks/bench_rollout_step.py \
        [--weights results/detector/weights/best.pt] [--trajectory square] [--controller pd]

The detector is the configured runtime and precision, exported from --weights into a temporary
folder by the export job's own function (as the study's export job makes it). Prints the medians
(ms) and two ratios: detection to action over the bare network (the tracker, GMC, the state
and the controller are the rest) and the step over render + detection to action + physics (the
rest: the mask's visible fraction, logging, the loop itself).
"""

from __future__ import annotations

import time

START = time.perf_counter()

import argparse  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from vtd3.config import load_config  # noqa: E402
from vtd3.loop.evaluation import make_controller, make_perception  # noqa: E402
from vtd3.loop.rollout import control_steps  # noqa: E402
from vtd3.perception.export import ExportedDetector, export_detector, model_path  # noqa: E402
from vtd3.perception.tracker import YoloPerception  # noqa: E402
from vtd3.sim.flight import Flight  # noqa: E402

IMPORTS = time.perf_counter() - START
ROOT = Path(__file__).resolve().parents[1]


class Clock:
    """Wraps a callable and records the duration of each call (s)."""

    def __init__(self, fn) -> None:
        self.fn, self.seconds = fn, []

    def __call__(self, *args, **kwargs):
        start = time.perf_counter()
        out = self.fn(*args, **kwargs)
        self.seconds.append(time.perf_counter() - start)
        return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", type=Path, default=ROOT / "results/detector/weights/best.pt")
    parser.add_argument("--config", type=Path, default=ROOT / "config/config.yaml")
    parser.add_argument("--trajectory", default="square")
    parser.add_argument("--controller", default="pd", choices=["pd"])
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    cfg = load_config(args.config)
    det = cfg.detector
    with tempfile.TemporaryDirectory(prefix="vtd3_bench_") as tmp:
        t0 = time.perf_counter()
        path = export_detector(args.weights, model_path(tmp, det.runtime, det.precision),
                               det.runtime, det.precision, det.imgsz,
                               ROOT / "results/dataset/data.yaml")
        export_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        perception = make_perception(cfg, "yolo", {"weights": path}, "cpu", args.threads)
        controller = make_controller(cfg, args.controller, {})
        load_s = time.perf_counter() - t0
        clocks = {name: Clock(getattr(Flight, name)) for name in ("render", "fly", "__init__")}
        observe = Clock(YoloPerception.observe)
        act = Clock(controller)
        network = Clock(None)
        compile_ = ExportedDetector._compile

        def timed_compile(self, shape):
            network.fn = compile_(self, shape)
            return network

        patches = [(Flight, name, clock) for name, clock in clocks.items()]
        patches += [(YoloPerception, "observe", observe), (ExportedDetector, "_compile",
                                                           timed_compile)]
        saved = [(owner, name, getattr(owner, name)) for owner, name, _ in patches]
        for owner, name, fn in patches:
            setattr(owner, name, (lambda f: lambda *a, **k: f(*a, **k))(fn))
        steps, rows = [], []
        try:
            t0 = time.perf_counter()
            loop = control_steps(cfg, args.trajectory, act, perception, 0, rows, progress=False)
            last = time.perf_counter()
            for _ in loop:
                now = time.perf_counter()
                steps.append(now - last)
                last = now
            loop_s = time.perf_counter() - t0
        finally:
            for owner, name, fn in saved:
                setattr(owner, name, fn)
    # The first step holds the world's building and the first frame's compilation.
    warm = slice(2, None)
    med = {name: 1e3 * float(np.median(np.asarray(values[warm]))) for name, values in (
        ("render", clocks["render"].seconds), ("observe", observe.seconds),
        ("act", act.seconds), ("network", network.seconds), ("physics", clocks["fly"].seconds),
        ("step", steps))}
    to_action = 1e3 * float(np.median((np.asarray(observe.seconds) + act.seconds)[warm]))
    parts = med["render"] + to_action + med["physics"]
    print(f"\nrollout {args.trajectory}, {args.controller} + yolo ({det.runtime} {det.precision}),"
          f" {args.threads} thread(s), {len(steps)} control steps, {len(rows)} rows")
    print(f"  start: imports {IMPORTS:.2f} s, export {export_s:.2f} s (the export job's, not a "
          f"rollout's), detector and controller {load_s:.2f} s, world "
          f"{sum(clocks['__init__'].seconds):.2f} s, first step {1e3 * steps[0]:.0f} ms")
    print(f"  loop {loop_s:.2f} s: {1e3 * loop_s / len(steps):.1f} ms a step on average")
    print("  medians (ms): " + ", ".join(f"{k} {v:.2f}" for k, v in med.items())
          + f", detection to action {to_action:.2f}")
    print(f"  detection to action / network: {to_action / med['network']:.3f} (bar 1.25)")
    print(f"  step / (render + detection to action + physics): {med['step'] / parts:.3f} "
          f"(bar 1.2)")


if __name__ == "__main__":
    main()
