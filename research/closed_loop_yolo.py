"""PD with YOLOv8 + BoT-SORT perception on the evaluation trajectories, against PD with the
oracle: tracking errors, how often the car was seen, and how often the target id changed.

    nice -n 10 python -m research.closed_loop_yolo [--weights results/detector/weights/best.pt]
        [--trajectories triangular square sawtooth square_wave] [--seeds 0 1] [--out DIR]
        [--yolo torch:2 openvino:2 openvino:4] [--camera 640x360 416x234]
        [--set '{pd: {kp: [23.5, 20.0]}}'] [--no-oracle]

Each --yolo entry is one YOLO perception, RUNTIME:GMC_DOWNSCALE (detector.runtime at the
configured precision, exported from --weights into the --out folder by the export job's function;
tracker.gmc_downscale); the default compares the loop before issue 13 (torch:2) with the
configured one. Each --camera entry, WIDTHxHEIGHT, flies every perception again with frames of
that size (camera.width, camera.height; default: the configured one), the field of view kept:
what the frame size does to the boxes the detector and the oracle read. --set merges a YAML
mapping onto config/config.yaml first (other PD gains, for example); --no-oracle flies the
YOLO perceptions alone.

An id change counts as "at an occlusion" when a row between the two detections had the car
less than half visible (visible_fraction < 0.5, ground truth), else "in view". Writes the logs
to --out (default: a temporary folder) and prints one line per trajectory and perception.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import pandas as pd
import yaml

from benchmarks.bench_control_step import camera_size
from vtd3.analysis.metrics import tracking_metrics
from vtd3.config import load_config, merge, read_yaml
from vtd3.loop.evaluation import make_controller, make_perception
from vtd3.loop.rollout import run_rollout
from vtd3.perception.export import export_detector, model_path

ROOT = Path(__file__).resolve().parents[1]


def id_changes(log: pd.DataFrame) -> tuple[int, int]:
    """(changes in view, changes at an occlusion) of the target id between detections."""
    in_view = at_occlusion = 0
    last_id, hidden_since = None, False
    for row in log.itertuples():
        hidden_since |= row.visible_fraction < 0.5
        if not row.detected:
            continue
        if last_id is not None and row.track_id != last_id:
            at_occlusion += hidden_since
            in_view += not hidden_since
        last_id, hidden_since = row.track_id, False
    return in_view, at_occlusion


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", type=Path, default=ROOT / "results/detector/weights/best.pt")
    parser.add_argument("--trajectories", nargs="+")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--out", type=Path)
    parser.add_argument("--yolo", nargs="+")
    parser.add_argument("--camera", nargs="+", type=camera_size)
    parser.add_argument("--set", default="{}", help="YAML mapping merged onto config.yaml")
    parser.add_argument("--oracle", action=argparse.BooleanOptionalAction, default=True)
    args = parser.parse_args()
    base = load_config(merge(read_yaml(ROOT / "config/config.yaml"), yaml.safe_load(args.set)))
    out = args.out or Path(tempfile.mkdtemp(prefix="vtd3_closed_loop_"))
    out.mkdir(parents=True, exist_ok=True)
    print(f"{'trajectory':<12} {'seed':>4} {'camera':<8} {'perception':<15} {'Xdif':>6} "
          f"{'Ydif':>6} {'JvX':>6} {'JvY':>6} {'JrmsX':>6} {'JrmsY':>6} {'seen':>6} "
          f"{'visible':>7} {'ids':>4} {'chg view':>8} {'chg occl':>8}")
    for width, height in args.camera or [(base.camera.width, base.camera.height)]:
        cfg = load_config(merge(base.raw, {"camera": {"width": width, "height": height}}))
        fly(cfg, args, out, f"{width}x{height}")
    print(f"logs in {out}")


def fly(cfg, args: argparse.Namespace, out: Path, camera: str) -> None:
    """PD with the oracle and each --yolo perception on the trajectories, frames as `cfg`
    renders them; one printed line and one log in `out` per run."""
    perceptions = {"oracle": make_perception(cfg, "oracle", {})} if args.oracle else {}
    for spec in args.yolo or ["torch:2", f"{cfg.detector.runtime}:{cfg.tracker.gmc_downscale}"]:
        runtime, downscale = spec.split(":")
        # best.pt runs in fp32 only; an export keeps the configured precision.
        detector = {"runtime": runtime, **({"precision": "fp32"} if runtime == "torch" else {})}
        variant = load_config(merge(cfg.raw, {"detector": detector,
                                              "tracker": {"gmc_downscale": int(downscale)}}))
        weights = args.weights
        if runtime != "torch":
            precision = variant.detector.precision
            weights = model_path(out / "export", runtime, precision)
            if not weights.is_file():
                export_detector(args.weights, weights, runtime, precision, cfg.detector.imgsz,
                                ROOT / "results/dataset/data.yaml")
        perceptions[f"{runtime}/gmc{downscale}"] = make_perception(variant, "yolo",
                                                                   {"weights": weights})
    runs = [(t, seed, name, perception) for t in args.trajectories or cfg.evaluate
            for seed in args.seeds for name, perception in perceptions.items()]
    for trajectory, seed, name, perception in runs:
        log = run_rollout(cfg, trajectory, make_controller(cfg, "pd", {}), perception, seed,
                          progress=False)
        log.to_csv(out / f"{trajectory}_{camera}_pd_{name.replace('/', '_')}_seed"
                         f"{seed}.csv", index=False)
        m = tracking_metrics(log, cfg.sim.desired_distance, cfg.px4.altitude_sp)
        view, occl = id_changes(log)
        ids = log.loc[log["detected"], "track_id"].nunique()
        print(f"{trajectory:<12} {seed:>4} {camera:<8} {name:<15} {m['Xdif']:6.2f} "
              f"{m['Ydif']:6.2f} {m['JvX']:6.2f} {m['JvY']:6.2f} {m['JrmsX']:6.2f} "
              f"{m['JrmsY']:6.2f} "
              f"{log['detected'].mean():6.1%} {(log['visible_fraction'] > 0).mean():7.1%} "
              f"{ids:4d} {view:8d} {occl:8d}", flush=True)


if __name__ == "__main__":
    main()
