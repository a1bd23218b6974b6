"""Median cost of one closed-loop control step: one render, perception, control, 72 physics steps.

    python benchmarks/bench_control_step.py [--steps 200] [--config config/config.yaml]
    python benchmarks/bench_control_step.py --camera 640x360 512x288 416x234
    taskset -c 0 python benchmarks/bench_control_step.py --perception yolo --threads 1
        [--weights results/detector/weights/best.pt] [--clock wall|cpu] [--camera 640x360 416x234]

Runs PD on the square trajectory (no walls, so one render a step) and prints the median of each
part and of the whole step, in milliseconds, one line per loop, every loop in one process.
Each loop runs once per `--camera` frame size (WIDTHxHEIGHT, the field of view kept; default
the config's). `--perception oracle` (default): the oracle's boxes. `--perception yolo`: three
loops, the first (at the first size) being the baseline:

    torch          best.pt in PyTorch, GMC at ultralytics' downscale 2, the mask rendered (the
                   loop before issue 13)
    exported       the configured detector.runtime / precision (exported from --weights into a
                   temporary folder by the export job's function) and tracker.gmc_downscale,
                   no mask: what a TD3 training step with YOLO costs (env.box: perception)
    exported+mask  the same with the mask rendered: what a rollout step costs (its log counts
                   the visible_fraction in the mask)

`--clock cpu` times with the process's CPU time instead of the wall clock: on a machine shared
with other jobs it leaves out the time spent waiting for the core.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from vtd3.config import load_config, merge
from vtd3.control.pd import PDController
from vtd3.perception.oracle import OraclePerception
from vtd3.perception.state import StateReference
from vtd3.sim.flight import Flight
from vtd3.sim.trajectories import CarPath

ROOT = Path(__file__).resolve().parents[1]


def camera_size(text: str) -> tuple[int, int]:
    """WIDTHxHEIGHT, e.g. 416x234."""
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"camera size {text!r}; expected WIDTHxHEIGHT, "
                                         "e.g. 416x234") from None
    return width, height


def control_loop(cfg, perception_factory, steps: int, segmentation: bool, clock) -> dict:
    """`steps` closed-loop steps of PD with the given perception; each part's times (ms)."""
    path = CarPath(cfg.trajectories["square"], cfg.vehicle)
    flight = Flight(cfg)
    parts: dict[str, list[float]] = {"render": [], "perceive+act": [], "physics": [], "step": []}
    try:
        flight.reset(path.pose, np.random.default_rng(0))
        ref = StateReference(cfg.camera.width / 2, flight.reference_area(path.pose(0.0), 40.0))
        perception = perception_factory(flight)
        perception.reset()
        pd = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
        for _ in range(steps):
            t0 = clock()
            frame = flight.render(segmentation=segmentation)
            t1 = clock()
            det = perception.observe(frame)
            vx, vy = pd.act(None if det is None else ref.state(det.box))
            t2 = clock()
            flight.fly(vx, vy)
            t3 = clock()
            for key, dt in zip(parts, (t1 - t0, t2 - t1, t3 - t2, t3 - t0), strict=True):
                parts[key].append(1000 * dt)
    finally:
        flight.close()
    return parts


def yolo_loops(cfg, weights: Path, threads: int, tmp: Path) -> dict:
    """(perception factory, render the mask?) of each loop `--perception yolo` compares."""
    from vtd3.perception.detector import load_detector
    from vtd3.perception.export import ExportedDetector, export_detector, model_path
    from vtd3.perception.tracker import YoloDetector, YoloPerception

    conf, imgsz = cfg.tracker.track_low_thresh, cfg.detector.imgsz
    det = cfg.detector
    path = export_detector(weights, model_path(tmp, det.runtime, det.precision), det.runtime,
                           det.precision, imgsz, ROOT / "results/dataset/data.yaml")
    before = dataclasses.replace(cfg.tracker, gmc_downscale=2)
    torch_detector = YoloDetector(load_detector(weights), imgsz, conf, threads=threads)
    exported = ExportedDetector(path, imgsz, conf, threads=threads)
    return {
        "torch": (lambda f: YoloPerception(torch_detector, before), True),
        f"exported ({det.runtime} {det.precision}, gmc {cfg.tracker.gmc_downscale})":
            (lambda f: YoloPerception(exported, cfg.tracker), False),
        "exported+mask": (lambda f: YoloPerception(exported, cfg.tracker), True),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--perception", choices=["oracle", "yolo"], default="oracle")
    parser.add_argument("--weights", type=Path, default=ROOT / "results/detector/weights/best.pt")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--clock", choices=["wall", "cpu"], default="wall")
    parser.add_argument("--camera", nargs="+", type=camera_size,
                        help="fly every loop once per frame size WIDTHxHEIGHT (default: config's)")
    args = parser.parse_args()
    clock = time.perf_counter if args.clock == "wall" else time.process_time
    torch.set_num_threads(args.threads)
    cfg = load_config(args.config)
    sizes = args.camera or [(cfg.camera.width, cfg.camera.height)]
    with tempfile.TemporaryDirectory(prefix="vtd3_bench_") as tmp:
        # One export and one detector per kind serve every size: the model's input is dynamic
        # and each loop's factory builds its own tracker.
        kinds = ({"oracle": (lambda f: OraclePerception(f.uid), True)}
                 if args.perception == "oracle"
                 else yolo_loops(cfg, args.weights, args.threads, Path(tmp)))
        loops = {}
        for w, h in sizes:
            sized = load_config(merge(cfg.raw, {"camera": {"width": w, "height": h}}))
            loops.update({f"{name} {w}x{h}": (sized, factory, seg)
                          for name, (factory, seg) in kinds.items()})
        results = {name: control_loop(loop_cfg, factory, args.steps, seg, clock)
                   for name, (loop_cfg, factory, seg) in loops.items()}
    print(f"\ncontrol step, {cfg.physics_steps_per_control} physics steps, "
          f"{args.threads} thread(s), "
          f"median of {args.steps} ({args.clock} clock; machine shared: compare within a run), ms:")
    width = max(len(name) for name in results)
    parts = list(next(iter(results.values())))
    print(f"  {'loop':{width}s} " + " ".join(f"{part:>12s}" for part in parts))
    for name, times in results.items():
        print(f"  {name:{width}s} " + " ".join(f"{statistics.median(times[part]):12.2f}"
                                               for part in parts))


if __name__ == "__main__":
    main()
