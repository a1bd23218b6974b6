"""Train one TD3 variant and fly it on the evaluation trajectories: the README's variant table.

    nice -n 10 python benchmarks/td3_variant.py --seed 0 [--perception oracle]
        [--set '{td3: {observe_command: false}}'] [--weights results/detector/weights/best.pt]
        [--out DIR]

The variant is config/config.yaml with the YAML mapping of --set merged on top. Prints the
issue's quality numbers (mean |s1|, |s2| over the last 200 training steps), the critic's Q over
vx at s1 = 0, 0.1 and 0.3 (everything else zero) with its best vx, and the tracking metrics of
the four rollouts. Writes model.zip, training.csv and rollouts.csv to --out (default: a
temporary folder). One run takes about 8 minutes with the oracle on one core.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch
import yaml

from vtd3.config import load_config, merge, read_yaml
from vtd3.control.td3 import train_td3
from vtd3.evaluation import make_controller, make_perception
from vtd3.metrics import tracking_metrics
from vtd3.rollout import run_rollout

ROOT = Path(__file__).resolve().parents[1]
S1_SLICE = (0.0, 0.1, 0.3)
VX = np.linspace(-1.0, 1.0, 9)


def critic_slice(model, s1: float) -> np.ndarray:
    """Q1(s, (vx, 0)) over VX, with s1 given and every other observed number zero."""
    obs = np.zeros((len(VX), model.observation_space.shape[0]), np.float32)
    obs[:, 0] = s1
    actions = np.stack([VX, np.zeros_like(VX)], axis=1).astype(np.float32)
    with torch.no_grad():
        q = model.critic.q1_forward(torch.from_numpy(obs), torch.from_numpy(actions))
    return q.numpy().ravel()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--perception", choices=["oracle", "yolo"], default="oracle")
    parser.add_argument("--set", default="{}", help="YAML mapping merged onto config.yaml")
    parser.add_argument("--weights", default=str(ROOT / "results/detector/weights/best.pt"))
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()

    overlay = yaml.safe_load(args.set) or {}
    cfg = load_config(merge(read_yaml(ROOT / "config/config.yaml"),
                            {**overlay, "perception": args.perception}))
    out = args.out or Path(tempfile.mkdtemp(prefix="td3_variant_"))
    out.mkdir(parents=True, exist_ok=True)
    perception = make_perception(cfg, args.perception, {"weights": args.weights})

    start = time.perf_counter()
    training = train_td3(cfg, perception, args.seed, progress=False)
    training.save(out / "model.zip", out / "training.csv")
    summary = training.summary()
    print(f"variant {overlay}, seed {args.seed}, {args.perception}: trained "
          f"{cfg.td3.total_steps} steps in {time.perf_counter() - start:.0f} s; last 200 steps: "
          f"mean |s1| {summary['last200_abs_s1']:.3f}, mean |s2| {summary['last200_abs_s2']:.3f}, "
          f"{summary['last200_lost']} lost")
    for s1 in S1_SLICE:
        q = critic_slice(training.model, s1)
        print(f"critic at s1 = {s1}: Q over vx/Max {[round(float(v), 2) for v in VX]} = "
              f"{[round(float(v), 1) for v in q]}, best vx/Max {VX[q.argmax()]:+.2f}")

    rows = {}
    for trajectory in cfg.evaluate:
        act = make_controller(cfg, "td3", {"model": str(out / "model.zip")})
        log = run_rollout(cfg, trajectory, act, perception, args.seed, progress=False)
        rows[trajectory] = {**tracking_metrics(log), "seen": float(log["detected"].mean())}
    table = pd.DataFrame(rows).T
    table.to_csv(out / "rollouts.csv")
    print(table.round(3).to_string())
    print(f"written to {out}")


if __name__ == "__main__":
    main()
