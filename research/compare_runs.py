"""One controller's metrics in two study runs, side by side: has a change of the loop (frame size,
detector, runtime) moved what the controller does?

    python -m research.compare_runs BEFORE/tables/metrics.csv AFTER/tables/metrics.csv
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


def compare(before: pd.DataFrame, after: pd.DataFrame, controller: str = "pd",
            tolerance: float = 25.0, floor: float = 0.003) -> pd.DataFrame:
    """Rows (trajectory, metric): the seed means `before` and `after` over the seeds both flew,
    the change in per cent and `moved`, True where the change exceeds both bounds."""
    runs = [run[run["controller"] == controller] for run in (before, after)]
    keys = ["trajectory", "seed"]
    both = runs[0][keys].merge(runs[1][keys], on=keys)
    if both.empty:
        raise ValueError(f"no (trajectory, seed) of {controller!r} in both runs")
    means = [run.merge(both, on=keys).groupby("trajectory", sort=False)[METRICS].mean()
             .stack().rename(name) for run, name in zip(runs, ("before", "after"), strict=True)]
    out = pd.concat(means, axis=1)
    out.index.names = ["trajectory", "metric"]
    out["change_pct"] = 100 * (out["after"] - out["before"]) / out["before"]
    bound = (out["before"].abs() * tolerance / 100).clip(lower=floor)
    out["moved"] = (out["after"] - out["before"]).abs() > bound
    out.attrs["seeds"] = sorted(both["seed"].unique().tolist())
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--controller", default="pd")
    parser.add_argument("--tolerance", type=float, default=25.0, help="per cent")
    parser.add_argument("--floor", type=float, default=0.003, help="in the metric's unit")
    args = parser.parse_args()
    try:
        table = compare(pd.read_csv(args.before), pd.read_csv(args.after), args.controller,
                        args.tolerance, args.floor)
    except ValueError as error:
        raise SystemExit(str(error)) from None
    print(f"{args.controller}: seed means, before -> after (change %), * over "
          f"{args.tolerance:g} % and {args.floor:g}; seeds {table.attrs['seeds']}")
    for trajectory, rows in table.groupby(level="trajectory", sort=False):
        cells = [f"{metric} {row.before:.3f} -> {row.after:.3f} ({row.change_pct:+.1f} %"
                 f"{'*' if row.moved else ''})" for (_, metric), row in rows.iterrows()]
        print(f"  {trajectory:12s} " + ", ".join(cells))
    print(f"{int(table['moved'].sum())} of {len(table)} (trajectory, metric) pairs moved more "
          f"than {args.tolerance:g} % and {args.floor:g}")


if __name__ == "__main__":
    main()
