"""What a trained TD3 policy's map says in numbers, beside the PD it is compared with.

    python -m research.policy_slopes --variant NAME [--seeds 0 1 2 3 4]
        [--variants research/td3_variants.yaml] [--models results/variants]
    python -m research.policy_slopes --config config/config.yaml OVERLAY.yaml \
        [--controller td3|td3_paper] --models results/controller/td3 [--seeds 0 1 2 3 4]

For each seed's model (MODELS/NAME/seed{N}/model.zip, as research/td3_variant.py leaves it;
with --config, the workflow's config files merged in order, MODELS/seed{N}/model.zip)
the policy map of Fig. 17 (src/vtd3/analysis/figures/policy_map.py: the command over a grid of
(s1, s2) from rest) and, for the same grid, PD's command from rest (the pd section's gains).
Printed per seed, in m/s:

    slope x / slope y   the fitted change of vx over s1 (at s2 = 0) and of vy over s2 (at
                        s1 = 0) across |s| <= 0.1, in m/s per unit of s; PD's are kp (20) and
                        -kp, since from rest its derivative term is zero
    corr x / corr y     the mean |policy - PD| over |s1| <= 0.3, |s2| <= 0.4 (the states the
                        rollouts see): how far the policy's law is from PD's there; for
                        td3.action residual this is the learnt correction itself
    sat x / sat y       the share of that window where the command is at +-Max

A slope far above PD's is a relay (the command jumps across the centre and chatters behind a
velocity loop that lags); one near zero leaves the axis to drift.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from research.kept import read_variants
from research.td3_variant import variant_config
from research.training_env_return import add_config_source, workflow_config
from vtd3.analysis.figures.policy_map import S1, S2, policy_map
from vtd3.control.pd import PDController
from vtd3.control.td3 import residual_base

ROOT = Path(__file__).resolve().parents[1]
CENTRE = 0.1  # |s| over which a slope is fitted
WINDOW = (0.3, 0.4)  # |s1|, |s2| of the states the rollouts see


def pd_map(cfg) -> np.ndarray:
    """PD's command / Max over the policy map's grid, from rest at each point."""
    out = np.empty((2, len(S2), len(S1)))
    for i, s2 in enumerate(S2):
        for j, s1 in enumerate(S1):
            pd = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
            out[:, i, j] = pd.act((float(s1), float(s2))) / cfg.sim.max_speed
    return out


def slopes(grid: np.ndarray, max_speed: float) -> tuple[float, float]:
    """(d vx / d s1 at s2 = 0, d vy / d s2 at s1 = 0) in m/s per unit, fitted over |s| <= CENTRE."""
    row, col = int(np.argmin(np.abs(S2))), int(np.argmin(np.abs(S1)))
    near1, near2 = np.abs(S1) <= CENTRE + 1e-9, np.abs(S2) <= CENTRE + 1e-9
    sx = np.polyfit(S1[near1], grid[0, row, near1], 1)[0]
    sy = np.polyfit(S2[near2], grid[1, near2, col], 1)[0]
    return float(sx * max_speed), float(sy * max_speed)


def summary(grid: np.ndarray, pd: np.ndarray, max_speed: float) -> dict[str, float]:
    window = np.ix_(np.abs(S2) <= WINDOW[1] + 1e-9, np.abs(S1) <= WINDOW[0] + 1e-9)
    sx, sy = slopes(grid, max_speed)
    out = {"slope x": sx, "slope y": sy}
    for axis, name in ((0, "x"), (1, "y")):
        out[f"corr {name}"] = float(np.mean(np.abs(grid[axis] - pd[axis])[window]) * max_speed)
        out[f"sat {name}"] = float(np.mean(np.abs(grid[axis])[window] >= 1 - 1e-6))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_config_source(parser)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--variants", type=Path, default=ROOT / "research/td3_variants.yaml")
    parser.add_argument("--models", type=Path, default=ROOT / "results/variants")
    args = parser.parse_args()
    if args.config:
        cfg, label = workflow_config(args.config, args.controller), args.controller
        models = args.models
    else:
        sets = {v["name"]: v["set"] for v in read_variants(args.variants)}
        if args.variant not in sets:
            raise SystemExit(f"variant {args.variant!r} is not in {args.variants}; expected one "
                             f"of {', '.join(sets)}")
        cfg, label = variant_config(sets[args.variant], "oracle"), args.variant
        models = args.models / args.variant
    max_speed = cfg.sim.max_speed
    pd = pd_map(cfg)
    rows = {"PD": summary(pd, pd, max_speed)}
    for seed in args.seeds:
        model = models / f"seed{seed}" / "model.zip"
        if not model.is_file():
            raise SystemExit(f"no model {model}: train it with python -m research.td3_variant")
        grid = policy_map(model, cfg.td3, max_speed, residual_base(cfg), cfg.sim.control_period_s)
        rows[f"seed {seed}"] = summary(grid, pd, max_speed)
    keys = list(rows["PD"])
    print(f"{label} (td3.action {cfg.td3.action}), m/s; window |s1| <= {WINDOW[0]}, "
          f"|s2| <= {WINDOW[1]}, from rest")
    print(f"{'':8s}" + "".join(f"{k:>10s}" for k in keys))
    for name, row in rows.items():
        print(f"{name:8s}" + "".join(f"{row[k]:10.2f}" for k in keys))


if __name__ == "__main__":
    main()
