"""The README's variant table, from what benchmarks/td3_variant.py wrote: one markdown row per
variant and one for PD, each the mean over the variant's seeds per trajectory.

    python benchmarks/variant_table.py NAME [NAME ...] [--out results/variants]
        [--seeds 0 1 2 3] [--perception yolo]

Rows: Xdif, Ydif, JvX, JvY per trajectory (in the order flown), the range over the trajectories
of the command's chatter and sign flips per axis and of the share of frames with the car seen
where at least half of it is visible, and then the issue's bar (checks met of 16) against PD's
mean over the same seeds. Reads OUT/NAME/variant.json and OUT/NAME/seedN/metrics.csv, and PD's
OUT/pd_PERCEPTION/seedN/metrics.csv; every variant must have been flown with one perception.
--seeds gives the rows of those seeds alone, also for a variant whose run has not finished
(no variant.json yet: its perception is then --perception's).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd

from vtd3.tables import QUALITY_BAR as BAR

ROOT = Path(__file__).resolve().parents[1]
MEANS = ["Xdif", "Ydif", "JvX", "JvY"]
RANGES = [("chatter_x", "chatter_y"), ("flips_x", "flips_y")]


def means(folder: Path, seeds: list[int]) -> pd.DataFrame:
    missing = [s for s in seeds if not (folder / f"seed{s}" / "metrics.csv").exists()]
    if missing:
        raise SystemExit(f"{folder}: no metrics.csv for seeds {missing}; run td3_variant.py")
    runs = pd.concat(pd.read_csv(folder / f"seed{s}" / "metrics.csv") for s in seeds)
    return runs.groupby("trajectory", sort=False).mean(numeric_only=True)


def seeds_label(seeds: list[int]) -> str:
    if len(seeds) > 1 and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(map(str, seeds))


def row(label: str, seeds: list[int], m: pd.DataFrame, bar: str) -> str:
    cells = [label, seeds_label(seeds)]
    cells += [" / ".join(f"{v:.3f}" if metric.startswith("J") else f"{v:.2f}"
                         for v in m[metric]) for metric in MEANS]
    for x, y in RANGES:
        cells.append(f"{m[x].min():.2f}-{m[x].max():.2f}; {m[y].min():.2f}-{m[y].max():.2f}")
    cells.append(f"{m['seen_visible'].min():.2f}-{m['seen_visible'].max():.2f}")
    cells.append(bar)
    return "| " + " | ".join(cells) + " |"


def bar_met(td3: pd.DataFrame, pd_: pd.DataFrame) -> str:
    ratio = td3[list(BAR)] / pd_.loc[td3.index, list(BAR)]
    met = sum(int((ratio.loc[t, m] < 1.0) if m == "Xdif" else (ratio.loc[t, m] <= BAR[m]))
              for t in ratio.index for m in BAR)
    return f"{met} of {ratio.size}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="+")
    parser.add_argument("--out", type=Path, default=ROOT / "results/variants")
    parser.add_argument("--seeds", type=int, nargs="+", help="these seeds of every variant")
    parser.add_argument("--perception", default="yolo",
                        help="with --seeds: a variant without variant.json was flown with it")
    args = parser.parse_args()
    specs = {}
    for name in args.names:
        spec = args.out / name / "variant.json"
        if spec.exists():
            specs[name] = json.loads(spec.read_text())
        elif not args.seeds:
            raise SystemExit(f"{spec} does not exist (its run has not finished): give --seeds")
        else:
            specs[name] = {"perception": args.perception}
        if args.seeds:
            specs[name]["seeds"] = args.seeds
    perceptions = {s["perception"] for s in specs.values()}
    if len(perceptions) != 1:
        raise SystemExit(f"the variants were flown with different perceptions {perceptions}")
    perception = perceptions.pop()
    seeds = sorted({tuple(s["seeds"]) for s in specs.values()})
    header = ("| controller (variant) | seeds | Xdif (m) | Ydif (m) | JvX (m/s) | JvY (m/s) | "
              "chatter x; y (m/s per step) | sign flips x; y | seen when visible | bar |")
    print(header)
    print("|" + "---|" * header.count(" | ") + "---|")
    for s in seeds:
        pd_ = means(args.out / f"pd_{perception}", list(s))
        print(row("PD (kp 20, kd 2)", list(s), pd_, "-"))
        for name, spec in specs.items():
            if tuple(spec["seeds"]) == s:
                td3 = means(args.out / name, list(s))
                print(row(f"TD3, `{name}`", list(s), td3, bar_met(td3, pd_)))


if __name__ == "__main__":
    main()
