"""What the PD search and the held-out trajectories add to a run: the wall time of one tuning
rollout with the search's projected boxes beside the same rollout with rendered mask boxes (the
baseline a rendering search would pay), and of one rollout on each held-out trajectory with the
study's perception (YOLO + BoT-SORT where the weights are given, else the oracle).

    python benchmarks/bench_pd_search.py --weights results/detector/weights/best.pt

It prints each time and the search's cost at the configured budget (trials x paths tuning
rollouts). One thread, as in the Snakemake jobs; compare numbers of one run only.
"""

from __future__ import annotations

import argparse
import time

import torch

from vtd3.analysis.pd_search import rollout_score, tuning_paths, tuning_perception
from vtd3.config import load_config
from vtd3.control.pd import Gains
from vtd3.loop.evaluation import make_controller, make_perception
from vtd3.loop.rollout import run_rollout
from vtd3.sim.trajectories import CarPath


def timed(run) -> float:
    start = time.perf_counter()
    run()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--weights", default=None, help="trained detector for the held-out runs")
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg = load_config(args.config)
    hand = Gains(kp=cfg.pd.kp, kd=cfg.pd.kd)
    path = tuning_paths(cfg)[:1]
    steps = len(run_rollout(cfg, path[0], make_controller(cfg, "pd", {}),
                            tuning_perception("projected"), 0, progress=False)) // 3
    cheap = timed(lambda: rollout_score(cfg, hand, path, tuning_perception("projected")))
    oracle = timed(lambda: rollout_score(cfg, hand, path, tuning_perception("oracle")))
    budget = cfg.pd_search.trials * cfg.pd_search.paths
    print(f"one tuning rollout ({steps} control steps): projected {cheap:.1f} s, rendered "
          f"oracle {oracle:.1f} s (x{oracle / cheap:.1f})")
    print(f"the search at its budget ({cfg.pd_search.trials} trials x {cfg.pd_search.paths} "
          f"paths = {budget} rollouts): projected {budget * cheap / 60:.1f} min, rendered "
          f"{budget * oracle / 60:.1f} min on one core")
    name = "yolo" if args.weights else "oracle"
    perception = make_perception(cfg, name, {"weights": args.weights})
    for trajectory in cfg.heldout:
        duration = CarPath(cfg.trajectories[trajectory], cfg.vehicle).duration
        seconds = timed(lambda t=trajectory: run_rollout(
            cfg, t, make_controller(cfg, "pd", {}), perception, 0, progress=False))
        print(f"held-out {trajectory} ({duration:.0f} s of car motion), PD with {name}: "
              f"{seconds:.1f} s")


if __name__ == "__main__":
    main()
