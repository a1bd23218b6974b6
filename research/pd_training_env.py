"""The PD baseline flown in TD3's training environment: what the issue's bar asks of a policy.

    nice -n 10 python -m research.pd_training_env [--perception oracle] [--steps 400]
        [--weights results/detector/weights/best.pt]

The bar is a mean |s1| < 0.05 and |s2| < 0.1 over the last 200 training steps, relocations
included. PD, with the study's gains and the study's env settings (config/config.yaml), shows
how low a good controller gets, and with `--perception yolo` how much of it is the detector's
box noise (the mean over steps 30-100 of each placement, when PD has settled). Prints the
means over all steps and per part of a placement.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from vtd3.config import load_config, merge, read_yaml
from vtd3.control.pd import PDController
from vtd3.loop.evaluation import make_perception
from vtd3.rl.env import VisualTrackingEnv

ROOT = Path(__file__).resolve().parents[1]
PARTS = ((0, 10), (10, 30), (30, 100))  # steps since the car was placed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--perception", choices=["oracle", "yolo"], default="oracle")
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--weights", default=str(ROOT / "results/detector/weights/best.pt"))
    args = parser.parse_args()

    cfg = load_config(merge(read_yaml(ROOT / "config/config.yaml"),
                            {"perception": args.perception}))
    env = VisualTrackingEnv(cfg, make_perception(cfg, args.perception, {"weights": args.weights}))
    pd = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
    obs, _ = env.reset(seed=args.seed)
    since, rows = 0, []
    for _ in range(args.steps):
        obs, _, terminated, truncated, info = env.step(pd.act(tuple(obs)) / cfg.sim.max_speed)
        rows.append((since, abs(info["s1"]), abs(info["s2"])))
        since += 1
        if terminated or truncated:
            obs, _ = env.reset()
            pd.reset()
            since = 0
    env.close()
    log = np.array(rows)
    lost = int(np.isnan(log[:, 1]).sum())
    print(f"PD in the training env, {args.perception}, {args.steps} steps ({lost} lost): "
          f"mean |s1| {np.nanmean(log[:, 1]):.3f}, mean |s2| {np.nanmean(log[:, 2]):.3f}")
    for lo, hi in PARTS:
        part = log[(log[:, 0] >= lo) & (log[:, 0] < hi)]
        print(f"  steps {lo}-{hi} of a placement: mean |s1| {np.nanmean(part[:, 1]):.3f}, "
              f"mean |s2| {np.nanmean(part[:, 2]):.3f}")


if __name__ == "__main__":
    main()
