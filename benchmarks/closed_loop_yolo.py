"""PD with YOLOv8 + BoT-SORT perception on the evaluation trajectories, against PD with the
oracle: tracking errors, how often the car was seen, and how often the target id changed.

    nice -n 10 python benchmarks/closed_loop_yolo.py [--weights results/detector/weights/best.pt]
        [--trajectories triangular square sawtooth square_wave] [--seed 0] [--out DIR]

An id change counts as "at an occlusion" when a row between the two detections had the car
less than half visible (visible_fraction < 0.5, ground truth), else "in view". Writes the logs
to --out (default: a temporary folder) and prints one line per trajectory and perception.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import pandas as pd

from vtd3.config import load_config
from vtd3.evaluation import make_controller, make_perception
from vtd3.metrics import tracking_metrics
from vtd3.rollout import run_rollout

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
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    cfg = load_config(ROOT / "config/config.yaml")
    out = args.out or Path(tempfile.mkdtemp(prefix="vtd3_closed_loop_"))
    out.mkdir(parents=True, exist_ok=True)
    perceptions = {"oracle": make_perception(cfg, "oracle", {}),
                   "yolo": make_perception(cfg, "yolo", {"weights": args.weights})}
    print(f"{'trajectory':<12} {'perception':<10} {'Xdif':>6} {'Ydif':>6} {'seen':>6} "
          f"{'visible':>7} {'ids':>4} {'chg view':>8} {'chg occl':>8}")
    for trajectory in args.trajectories or cfg.evaluate:
        for name, perception in perceptions.items():
            log = run_rollout(cfg, trajectory, make_controller(cfg, "pd", {}), perception,
                              args.seed, progress=False)
            log.to_csv(out / f"{trajectory}_pd_{name}_seed{args.seed}.csv", index=False)
            m = tracking_metrics(log, cfg.sim.desired_distance, cfg.px4.altitude_sp)
            view, occl = id_changes(log)
            ids = log.loc[log["detected"], "track_id"].nunique()
            print(f"{trajectory:<12} {name:<10} {m['Xdif']:6.2f} {m['Ydif']:6.2f} "
                  f"{log['detected'].mean():6.1%} {(log['visible_fraction'] > 0).mean():7.1%} "
                  f"{ids:4d} {view:8d} {occl:8d}", flush=True)
    print(f"logs in {out}")


if __name__ == "__main__":
    main()
