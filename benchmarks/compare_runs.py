"""One controller's metrics in two study runs, side by side: has a change of the loop (frame size,
detector, runtime) moved what the controller does?

    python benchmarks/compare_runs.py BEFORE/tables/metrics.csv AFTER/tables/metrics.csv
        [--controller pd] [--tolerance 25] [--floor 0.003]

Prints, per trajectory and metric, the seed mean of each run and the change in per cent, and
marks a change over the bound of tests/test_rollout.py (more than --tolerance per cent and more
than --floor in the metric's unit: `pytest.approx(rel=0.25, abs=0.003)`), the bound within which
a change of the loop is taken to leave PD's metrics as they were (issue 13). Only the seeds both
runs flew are compared.
"""

from __future__ import annotations

import argparse

import pandas as pd

METRICS = ["Xdif", "Ydif", "Zdif", "JvX", "JvY", "JrmsX", "JrmsY"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--controller", default="pd")
    parser.add_argument("--tolerance", type=float, default=25.0, help="per cent")
    parser.add_argument("--floor", type=float, default=0.003, help="in the metric's unit")
    args = parser.parse_args()
    runs = [pd.read_csv(path) for path in (args.before, args.after)]
    runs = [run[run["controller"] == args.controller] for run in runs]
    keys = ["trajectory", "seed"]
    both = runs[0].merge(runs[1][keys], on=keys).pipe(lambda r: r[keys])
    if both.empty:
        raise SystemExit(f"no (trajectory, seed) of {args.controller!r} in both runs")
    means = [run.merge(both, on=keys).groupby("trajectory", sort=False)[METRICS].mean()
             for run in runs]
    change = 100 * (means[1] - means[0]) / means[0]
    bound = (means[0].abs() * args.tolerance / 100).clip(lower=args.floor)
    moved = (means[1] - means[0]).abs() > bound
    over, seeds = 0, sorted(both["seed"].unique().tolist())
    print(f"{args.controller}: seed means, before -> after (change %), * over "
          f"{args.tolerance:g} % and {args.floor:g}; seeds {seeds}")
    for trajectory in means[0].index:
        cells = []
        for metric in METRICS:
            pct = change.loc[trajectory, metric]
            flag = "*" if moved.loc[trajectory, metric] else ""
            over += bool(flag)
            cells.append(f"{metric} {means[0].loc[trajectory, metric]:.3f} -> "
                         f"{means[1].loc[trajectory, metric]:.3f} ({pct:+.1f} %{flag})")
        print(f"  {trajectory:12s} " + ", ".join(cells))
    print(f"{over} of {change.size} (trajectory, metric) pairs moved more than "
          f"{args.tolerance:g} % and {args.floor:g}")


if __name__ == "__main__":
    main()
