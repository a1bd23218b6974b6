"""The PD gain search behind controller `pd_tuned`.

The paper compares TD3 with a PD whose gains it never gives; ours (`pd`: kp 20, kd 2 on both
axes) were chosen by hand. `search_gains` looks for (kp, kd) of each axis that minimise
Xdif + Ydif, subject to a jitter bound: JvX and JvY at most those of the hand gains. A lower
error bought with a shakier flight would not be a fairer baseline, only another trade-off.

Where. On `tuning_paths`: seeded random multi-leg paths (`random_waypoints`) driven with the
evaluation's speed profile (`CarPath`: accelerate, cruise, brake, stop and turn), starting where
the evaluation trajectories start. None of them is an evaluated or held-out trajectory, so the
tuned PD is scored on paths it was not tuned on, as TD3 is.

How. Optuna's TPE sampler (seeded, so a search is deterministic: the rollouts are too) with
the jitter bound as its constraints, kp log-uniform and kd uniform in the configured ranges.
TPE over a grid: the space has four dimensions, so a grid of 5 values per gain is 625 gain
sets, against the 40 of the default budget. The hand gains are the first trial; they meet the
bound with equality, so the search returns them at worst.

Boxes. The tuning rollouts see the projected box (`perception/projected.py`, no frame rendered:
a tuning path has no wall, so it is the mask box within a pixel) or the rendered mask box
(`oracle`). research/pd_rank_yolo.py checks that gains rank the same with YOLO in the loop.

The result is `gains.json`, which the `pd_tuned` rollouts read through `read_gains`: a damaged
file stops the job that reads it with the file named.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from vtd3.analysis.metrics import tracking_metrics
from vtd3.config import Config, PDSearchParams, Trajectory
from vtd3.control.pd import Gains, PDController
from vtd3.ground import GROUND_CENTRE, GROUND_HALF_SIZE
from vtd3.jobs import write_json
from vtd3.loop.rollout import run_rollout
from vtd3.perception.base import PerceptionFactory
from vtd3.perception.oracle import OraclePerception
from vtd3.perception.projected import ProjectedPerception
from vtd3.sim.trajectories import CarPose, random_waypoints

GROUND_MARGIN = 10.0  # m between a tuning path's corner and the ground's edge, as in training
SCORED = ("Xdif", "Ydif", "JvX", "JvY")
TRIAL_COLUMNS = ("trial", "kp_x", "kp_y", "kd_x", "kd_y", *SCORED, "objective", "feasible")


Score = Mapping[str, float]  # Xdif, Ydif, JvX, JvY of one gain set
Evaluate = Callable[[Gains], Score]


# ----------------------------------------------------------------------------- tuning paths


def ahead_on_ground(start_y: float) -> Callable[[float, float], bool]:
    """Whether a corner lies on the ground less GROUND_MARGIN and never behind the car's start
    (y >= `start_y`), so that the drone, 40 m behind the car in -y, stays over the ground as on
    the evaluation paths."""
    reach = GROUND_HALF_SIZE - GROUND_MARGIN
    cx, cy = GROUND_CENTRE[0], GROUND_CENTRE[1]
    return lambda x, y: abs(x - cx) <= reach and start_y <= y <= cy + reach


def random_path(rng: np.random.Generator, start: tuple[float, float], legs: int,
                leg_length: tuple[float, float], max_turn_deg: float,
                heading_deg: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """A random path from `start`: the first heading drawn in `heading_deg`, then
    `random_waypoints` (legs of `leg_length`, turns up to `max_turn_deg`) with corners
    `ahead_on_ground`. The tuning paths and the held-out polyline of config.yaml are drawn so."""
    heading = math.radians(rng.uniform(*heading_deg))
    return random_waypoints(CarPose(start[0], start[1], heading, 0.0), legs, leg_length,
                            math.radians(max_turn_deg), ahead_on_ground(start[1]), rng)


def tuning_paths(cfg: Config) -> list[Trajectory]:
    """The search's `pd_search.paths` random paths (`random_path`), drawn from
    `pd_search.seed`, each from the evaluation's car start (40 m ahead of the drone). No walls."""
    search = cfg.pd_search
    rng = np.random.default_rng(np.random.SeedSequence(search.seed).spawn(2)[0])
    start = (cfg.drone.start[0], cfg.drone.start[1] + cfg.sim.desired_distance)
    paths = []
    for i in range(search.paths):
        waypoints = random_path(rng, start, search.legs, search.leg_length,
                                search.max_turn_deg, search.heading_deg)
        if len(waypoints) < 2:
            raise RuntimeError(f"tuning path {i} found no leg on the ground from {start}")
        paths.append(Trajectory(f"tuning{i}", waypoints, ()))
    return paths


def tuning_perception(name: str) -> PerceptionFactory:
    """The boxes of `pd_search.perception`: projected (exact, no frame) or oracle (mask)."""
    if name == "projected":
        unused = np.random.default_rng(0)  # exact boxes: no noise is drawn
        return lambda flight: ProjectedPerception(flight, None, unused)
    if name == "oracle":
        return lambda flight: OraclePerception(flight.uid)
    raise ValueError(f"unknown tuning perception {name!r}; expected projected, oracle")


def rollout_score(cfg: Config, gains: Gains, paths: list[Trajectory],
                  perception: PerceptionFactory) -> dict[str, float]:
    """Xdif, Ydif, JvX and JvY of `gains`, each the mean over `paths`; path i is flown with
    seed pd_search.seed + i (the drone's start jitter), whatever the gains."""
    scores = []
    for i, path in enumerate(paths):
        pd_ = PDController(gains.params(cfg.pd), cfg.sim.control_period_s,
                           cfg.sim.max_speed)
        log = run_rollout(cfg, path, pd_.act, perception, cfg.pd_search.seed + i,
                          progress=False)
        metrics = tracking_metrics(log, cfg.sim.desired_distance, cfg.px4.altitude_sp)
        scores.append([metrics[k] for k in SCORED])
    return dict(zip(SCORED, np.mean(scores, axis=0).tolist(), strict=True))


# ----------------------------------------------------------------------------- search


@dataclass(frozen=True)
class SearchResult:
    best: Gains
    hand: Gains
    best_score: dict[str, float]
    hand_score: dict[str, float]
    trials: pd.DataFrame  # TRIAL_COLUMNS, one row per trial in the order tried


def objective(score: Score) -> float:
    return float(score["Xdif"] + score["Ydif"])


def search_gains(evaluate: Evaluate, hand: Gains, search: PDSearchParams,
                 progress: bool = False) -> SearchResult:
    """TPE over (kp_x, kp_y, kd_x, kd_y) in the configured ranges for `search.trials` trials,
    the hand gains first; minimises Xdif + Ydif subject to JvX <= the hand's JvX and JvY <= the
    hand's JvY (both from `evaluate`). Returns the feasible trial of least objective (the
    earliest of equal ones)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    hand_score = dict(evaluate(hand))
    bound = (hand_score["JvX"], hand_score["JvY"])
    sampler = optuna.samplers.TPESampler(seed=search.seed, multivariate=True)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    study.enqueue_trial({"kp_x": hand.kp[0], "kp_y": hand.kp[1],
                         "kd_x": hand.kd[0], "kd_y": hand.kd[1]})
    rows: list[dict[str, Any]] = []

    def trial_objective(trial: Any) -> float:
        gains = Gains(
            kp=(trial.suggest_float("kp_x", *search.kp_range, log=True),
                trial.suggest_float("kp_y", *search.kp_range, log=True)),
            kd=(trial.suggest_float("kd_x", *search.kd_range),
                trial.suggest_float("kd_y", *search.kd_range)))
        # The first trial is the hand gains, already flown for the bound: not flown twice.
        score = hand_score if trial.number == 0 else dict(evaluate(gains))
        excess = (score["JvX"] - bound[0], score["JvY"] - bound[1])
        trial.set_constraint("JvX", excess[0])  # feasible where every value is <= 0
        trial.set_constraint("JvY", excess[1])
        rows.append({"trial": trial.number, "kp_x": gains.kp[0], "kp_y": gains.kp[1],
                     "kd_x": gains.kd[0], "kd_y": gains.kd[1], **score,
                     "objective": objective(score), "feasible": max(excess) <= 0.0})
        return objective(score)

    study.optimize(trial_objective, n_trials=search.trials, show_progress_bar=progress)
    trials = pd.DataFrame(rows, columns=list(TRIAL_COLUMNS))
    feasible = trials[trials["feasible"]]
    best_row = feasible.loc[feasible["objective"].idxmin()]
    best = Gains(kp=(float(best_row["kp_x"]), float(best_row["kp_y"])),
                 kd=(float(best_row["kd_x"]), float(best_row["kd_y"])))
    return SearchResult(best=best, hand=hand, best_score={k: float(best_row[k]) for k in SCORED},
                        hand_score=hand_score, trials=trials)


def tune_pd(cfg: Config, progress: bool = False) -> tuple[SearchResult, list[Trajectory]]:
    """The configured search: the hand gains of `cfg.pd` against TPE on the tuning paths."""
    paths = tuning_paths(cfg)
    hand = Gains(kp=cfg.pd.kp, kd=cfg.pd.kd)
    boxes = tuning_perception(cfg.pd_search.perception)
    result = search_gains(lambda g: rollout_score(cfg, g, paths, boxes), hand, cfg.pd_search,
                          progress)
    return result, paths


# ----------------------------------------------------------------------------- gains file


def write_gains(path: str | os.PathLike[str], result: SearchResult,
                paths: list[Trajectory], search: PDSearchParams) -> None:
    """gains.json: the tuned gains, the hand gains, both scores on the tuning paths, the
    paths themselves and the search's budget (what a reader needs to judge the gains)."""
    write_json(path, {
        **result.best.as_dict(),
        "objective": "Xdif + Ydif, subject to JvX <= hand JvX and JvY <= hand JvY",
        "tuned_score": result.best_score,
        "hand": result.hand.as_dict(),
        "hand_score": result.hand_score,
        "trials": int(len(result.trials)),
        "feasible_trials": int(result.trials["feasible"].sum()),
        "perception": search.perception,
        "seed": search.seed,
        "tuning_paths": {p.name: [list(w) for w in p.waypoints] for p in paths},
    })
