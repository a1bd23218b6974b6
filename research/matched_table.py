"""docs/td3.md's tables of variants run through the workflow against PD's front, printed from
the tables each run left and research/variants/workflow/ keeps, so no cell is typed by hand.

    python -m research.matched_table NAME[:CONTROLLER][=LABEL] [...] [--kept KEPT]

One row per argument, in the order given, on each axis (x: Xdif against JvX, y: Ydif against
JvY): per trajectory the accuracy at equal smoothness against the front in % with its
interval, then the controller's mean error and jitter over the seeds, all read from
KEPT/NAME/matched.csv's rows of CONTROLLER (default td3). LABEL (default NAME) names the row.
Below the tables, per row, the pairs of summary.csv's (trajectory, metric) in which the
controller is better or worse than the hand PD, the interval clear of zero.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from vtd3.analysis.tables import prefix

ROOT = Path(__file__).resolve().parents[1]
KEPT = ROOT / "research/variants/workflow"
TRAJECTORIES = ["triangular", "square", "sawtooth", "square_wave"]
AXES = {"x": "**x axis: Xdif against JvX**", "y": "**y axis: Ydif against JvY**"}
HEADER = "| variant | triangular | square | sawtooth | square wave |"
SEPARATOR = "|---|---|---|---|---|"


@dataclass(frozen=True)
class Row:
    name: str
    controller: str = "td3"
    label: str = ""

    @property
    def shown(self) -> str:
        return self.label or self.name


def parse_row(arg: str) -> Row:
    """NAME[:CONTROLLER][=LABEL], as the command line and the docs' marker give a row."""
    spec, _, label = arg.partition("=")
    name, _, controller = spec.partition(":")
    if not name or (":" in spec and not controller) or ("=" in arg and not label):
        raise SystemExit(f"{arg!r}: expected NAME[:CONTROLLER][=LABEL]")
    return Row(name, controller or "td3", label)


def signed(x: float) -> str:
    return f"{x:+.1f}"


def cell(row: pd.Series) -> str:
    """Accuracy [low, high], or "undefined" where the front has no value at the controller's
    jitter (accuracy NaN); then the mean error (m, 2 decimals) and jitter (m/s, 3 decimals)."""
    if math.isnan(row["accuracy_pct"]):
        accuracy = "undefined"
    elif math.isnan(row["accuracy_low"]) or math.isnan(row["accuracy_high"]):
        accuracy = f"{signed(row['accuracy_pct'])} (no interval)"
    else:
        accuracy = (f"{signed(row['accuracy_pct'])} [{signed(row['accuracy_low'])}, "
                    f"{signed(row['accuracy_high'])}]")
    return f"{accuracy}<br>{row['error_mean']:.2f} m, {row['jitter_mean']:.3f} m/s"


def matched_rows(kept: Path, row: Row) -> pd.DataFrame:
    """The controller's rows of matched.csv indexed by (trajectory, axis); refused where the
    controller is missing, a pair is missing or a pair appears twice, since a table cell must
    come from exactly one row."""
    path = kept / row.name / "matched.csv"
    if not path.exists():
        raise SystemExit(f"{path}: not kept")
    matched = pd.read_csv(path)
    mine = matched[matched["controller"] == row.controller]
    if mine.empty:
        raise SystemExit(f"{path}: no rows of controller {row.controller!r}; it has "
                         f"{sorted(set(matched['controller']))}")
    twice = mine[mine.duplicated(["trajectory", "axis"], keep=False)]
    if not twice.empty:
        pairs = sorted(set(zip(twice["trajectory"], twice["axis"], strict=True)))
        raise SystemExit(f"{path}: controller {row.controller!r} has more than one row for "
                         f"(trajectory, axis) {pairs}")
    mine = mine.set_index(["trajectory", "axis"])
    missing = [(t, a) for a in AXES for t in TRAJECTORIES if (t, a) not in mine.index]
    if missing:
        raise SystemExit(f"{path}: controller {row.controller!r} has no row for {missing}")
    return mine


def tables(rows: list[Row], kept: Path = KEPT) -> dict[str, list[str]]:
    """Per axis, the markdown lines of its table (header first), one line per row."""
    matched = [matched_rows(kept, r) for r in rows]
    out = {}
    for axis in AXES:
        lines = [HEADER, SEPARATOR]
        for r, m in zip(rows, matched, strict=True):
            cells = [cell(m.loc[(t, axis)]) for t in TRAJECTORIES]
            lines.append(f"| {r.shown} | " + " | ".join(cells) + " |")
        out[axis] = lines
    return out


def pairs_vs_pd(kept: Path, row: Row) -> dict[str, int]:
    """Of summary.csv's (trajectory, metric) pairs on the evaluation trajectories: how many,
    and in how many the controller is better than the hand PD (the interval's low end above
    zero) or worse (its high end below zero)."""
    path = kept / row.name / "summary.csv"
    if not path.exists():
        raise SystemExit(f"{path}: not kept")
    summary = pd.read_csv(path)
    p = prefix(row.controller)
    low, high = f"{p}ci_low_vs_pd", f"{p}ci_high_vs_pd"
    if low not in summary or high not in summary:
        raise SystemExit(f"{path}: no {low}/{high} columns for controller {row.controller!r}")
    rows = summary[summary["trajectory"].isin(TRAJECTORIES)]
    if rows.duplicated(["trajectory", "metric"]).any():
        raise SystemExit(f"{path}: a (trajectory, metric) pair appears twice")
    return {"pairs": len(rows), "better": int((rows[low] > 0).sum()),
            "worse": int((rows[high] < 0).sum())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rows", nargs="+", metavar="NAME[:CONTROLLER][=LABEL]")
    parser.add_argument("--kept", type=Path, default=KEPT)
    args = parser.parse_args()
    rows = [parse_row(a) for a in args.rows]
    for axis, lines in tables(rows, args.kept).items():
        print("\n".join([AXES[axis], "", *lines, ""]))
    for r in rows:
        n = pairs_vs_pd(args.kept, r)
        print(f"{r.shown}: better than the hand PD on {n['better']} of {n['pairs']} pairs, "
              f"worse on {n['worse']}")


if __name__ == "__main__":
    main()
