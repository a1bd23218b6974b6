"""Do PD gains rank the same with YOLO in the loop as with the search's cheap boxes?

The PD search (rule tune_pd) scores gain sets on projected boxes (no frame rendered). This takes
a few of its trials (the hand gains, the tuned ones and others spread over the objective),
flies each again on the same tuning paths with the trained YOLOv8 + BoT-SORT on rendered
frames, and prints both scores side by side and Spearman's rank correlation of the objective
(Xdif + Ydif) and of the jitter (JvX + JvY) between the two. It also times one tuning rollout
each way, the cost the search saves.

    python -m research.pd_rank_yolo --gains 6 \
        --trials results/controller/pd_tuned/trials.csv \
        --weights results/detector/weights/best.pt     # a symlink to a trained detector works

`--gain kp_x,kp_y,kd_x,kd_y` adds a gain set by hand (repeatable); `--paths 1` flies only the
first tuning path; `--out` keeps every row, appended to the file as soon as it is flown, and the
correlation is over all of its rows, so a check can be run in parts (before the search ends,
then its result); `--summarize` only prints the correlation of the rows in `--out`.
Each YOLO rollout takes about 250 control steps of render + YOLO + BoT-SORT (some 25 s on the
reference machine); the default 6 gain sets on 2 paths are 12 of them.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from vtd3.analysis.pd_search import (
    SCORED,
    objective,
    rollout_score,
    tuning_paths,
    tuning_perception,
)
from vtd3.config import load_config
from vtd3.control.pd import Gains
from vtd3.loop.evaluation import make_perception


def pick(trials: pd.DataFrame, n: int) -> pd.DataFrame:
    """The hand gains (trial 0), the best feasible trial, and n - 2 more evenly spread over
    the objective's ranks, so the check covers good, middling and poor gains."""
    best = trials[trials["feasible"]]["objective"].idxmin()
    ranked = trials.sort_values("objective").index.to_list()
    spread = [ranked[round(i)] for i in np.linspace(0, len(ranked) - 1, n)]
    chosen = list(dict.fromkeys([0, best, *spread]))
    while len(chosen) > n and len(chosen) > 2:
        chosen.pop()  # drop from the spread's worst end beyond n
    return trials.loc[chosen]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--trials", default="results/controller/pd_tuned/trials.csv")
    parser.add_argument("--weights", default="results/detector/weights/best.pt")
    parser.add_argument("--gains", type=int, default=6, help="trials to fly with YOLO (0: none)")
    parser.add_argument("--gain", action="append", default=[], help="kp_x,kp_y,kd_x,kd_y")
    parser.add_argument("--paths", type=int, default=None, help="first N tuning paths only")
    parser.add_argument("--out", default=None, help="CSV the rows are appended to")
    parser.add_argument("--summarize", action="store_true", help="only summarize --out")
    args = parser.parse_args()
    if args.summarize:
        summarize(pd.read_csv(args.out))
        return
    torch.set_num_threads(1)  # as in the Snakemake jobs

    cfg = load_config(args.config)
    paths = tuning_paths(cfg)[:args.paths]
    chosen = pick(pd.read_csv(args.trials), args.gains) if args.gains else pd.DataFrame()
    for i, text in enumerate(args.gain):
        kp_x, kp_y, kd_x, kd_y = map(float, text.split(","))
        chosen = pd.concat([chosen, pd.DataFrame([{"trial": -1 - i, "kp_x": kp_x, "kp_y": kp_y,
                                                    "kd_x": kd_x, "kd_y": kd_y}])])
    cheap = tuning_perception(cfg.pd_search.perception)
    yolo = make_perception(cfg, "yolo", {"weights": args.weights})
    print(f"{len(chosen)} gain sets on {len(paths)} tuning paths; search boxes: "
          f"{cfg.pd_search.perception}, against YOLO + BoT-SORT ({args.weights})")

    rows, times = [], {"cheap": [], "yolo": []}
    for _, trial in chosen.iterrows():
        gains = Gains(kp=(trial["kp_x"], trial["kp_y"]), kd=(trial["kd_x"], trial["kd_y"]))
        start = time.perf_counter()
        again = rollout_score(cfg, gains, paths, cheap)
        times["cheap"].append((time.perf_counter() - start) / len(paths))
        start = time.perf_counter()
        seen = rollout_score(cfg, gains, paths, yolo)
        times["yolo"].append((time.perf_counter() - start) / len(paths))
        # The search's own number, flown again on the same paths: the rollouts are
        # deterministic.
        if trial["trial"] >= 0 and len(paths) == cfg.pd_search.paths:
            assert np.isclose(objective(again), trial["objective"]), (again, trial)
        rows.append({"trial": int(trial["trial"]), "paths": len(paths),
                     "kp": f"{gains.kp[0]:.1f}/{gains.kp[1]:.1f}",
                     "kd": f"{gains.kd[0]:.2f}/{gains.kd[1]:.2f}",
                     "objective_cheap": objective(again), "objective_yolo": objective(seen),
                     "jitter_cheap": again["JvX"] + again["JvY"],
                     "jitter_yolo": seen["JvX"] + seen["JvY"],
                     **{f"{k}_yolo": seen[k] for k in SCORED}})
        print(pd.DataFrame(rows[-1:]).to_string(index=False, header=len(rows) == 1,
                                                float_format="%.3f"), flush=True)
        if args.out:
            out = Path(args.out)
            pd.DataFrame(rows[-1:]).to_csv(out, mode="a", header=not out.exists(), index=False)
    print(f"one tuning rollout: {cfg.pd_search.perception} {np.median(times['cheap']):.1f} s "
          f"(median), YOLO {np.median(times['yolo']):.1f} s, on this machine in this run")
    summarize(pd.read_csv(args.out) if args.out else pd.DataFrame(rows))


def summarize(table: pd.DataFrame) -> None:
    """Spearman's rho between the cheap boxes' and YOLO's objective and jitter."""
    print(f"\n{len(table)} gain sets:\n" + table.to_string(index=False, float_format="%.3f"))
    rho_obj = table["objective_cheap"].corr(table["objective_yolo"], method="spearman")
    rho_jit = table["jitter_cheap"].corr(table["jitter_yolo"], method="spearman")
    same_best = table["objective_cheap"].idxmin() == table["objective_yolo"].idxmin()
    print(f"\nSpearman rank correlation, cheap boxes against YOLO, over {len(table)} gain "
          f"sets: objective (Xdif + Ydif) {rho_obj:.3f}, jitter (JvX + JvY) {rho_jit:.3f}; "
          f"the same gain set is best with both: {same_best}")


if __name__ == "__main__":
    main()
