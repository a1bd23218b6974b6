"""Cost of the bootstrap intervals: the tables and the claims check on synthetic runs.

    python benchmarks/bench_intervals.py [--seeds 5] [--resamples 9999]

Times the tables job's computation (summary, range) and the claims check's for the paper's four
trajectories and two held-out ones, seven metrics, PD, the tuned PD and TD3, once with the
given resamples and once, as the baseline, with the smallest the schema allows (100), so both
numbers come from the same run on the same (possibly loaded) machine.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pandas as pd

from vtd3.analysis.claims import check_claims, load_claims
from vtd3.analysis.intervals import Bootstrap
from vtd3.analysis.metrics import METRICS
from vtd3.analysis.tables import improvement_range, summary_table

HELDOUT = ("loop", "polyline")


def synthetic(seeds: int, trajectories: tuple[str, ...]) -> pd.DataFrame:
    """metrics.csv rows: PD around 10, the tuned PD 20 % and TD3 25 % below it, with noise."""
    rng = np.random.default_rng(0)
    rows = []
    for t in trajectories:
        for seed in range(seeds):
            base = 10 + rng.normal(0, 1, len(METRICS))
            for c, share in (("pd", 1.0), ("pd_tuned", 0.8), ("td3", 0.75)):
                noisy = base * share + rng.normal(0, 0.3, len(METRICS))
                rows.append({"trajectory": t, "controller": c, "seed": seed,
                             **dict(zip(METRICS, noisy, strict=True))})
    return pd.DataFrame(rows)


def timed(metrics: pd.DataFrame, boot: Bootstrap) -> tuple[float, float]:
    paper = load_claims("paper/claims.yaml")
    evaluated = metrics[~metrics["trajectory"].isin(HELDOUT)]
    start = time.perf_counter()
    summary_table(evaluated, paper, boot)
    summary_table(metrics[metrics["trajectory"].isin(HELDOUT)], paper, boot)
    improvement_range(evaluated, paper, boot)
    tables = time.perf_counter() - start
    start = time.perf_counter()
    check_claims(paper, evaluated, 5.0, boot)
    return tables, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--resamples", type=int, default=9999)
    args = parser.parse_args()
    paper = load_claims("paper/claims.yaml")
    metrics = synthetic(args.seeds, (*paper.trajectories, *HELDOUT))
    for resamples in (100, args.resamples):
        tables, claims = timed(metrics, Bootstrap(resamples, 0.95, 0))
        print(f"{args.seeds} seeds, {resamples} resamples: tables {tables:.1f} s, "
              f"claims check {claims:.1f} s")


if __name__ == "__main__":
    main()
