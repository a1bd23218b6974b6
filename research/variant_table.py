"""docs/td3.md's variant tables, from the seeds research/td3_variant.py kept: one markdown row
per variant and one for PD, each the mean over the variant's seeds per trajectory.

    python -m research.variant_table NAME [NAME ...] [--seeds 0 1 2 3 4]
        [--kept research/variants] [--variants research/td3_variants.yaml]

Rows: Xdif, Ydif, JvX, JvY per trajectory (in the order flown), the range over the trajectories
of the command's chatter and sign flips per axis and of the share of frames with the car seen
where at least half of it is visible, and then the issue's bar (checks met of 16) against PD's
mean over the same seeds. Reads KEPT/NAME/seedN/{metrics.csv, seed.json} and PD's
KEPT/pd_PERCEPTION/seedN/metrics.csv. Without --seeds a variant's row is every seed kept for it;
variants with the same seeds share one PD row. A kept seed whose variant is in --variants must
have been run with the set that file gives it now, and all seeds, PD's too, with one perception
and one detector (the SHA-256 of its weights): the table never mixes a changed recipe, another
perception or a detector trained again into a row.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from research.kept import kept_seeds, means, read_variants, records
from vtd3.analysis.tables import QUALITY_BAR as BAR

ROOT = Path(__file__).resolve().parents[1]
MEANS = ["Xdif", "Ydif", "JvX", "JvY"]
RANGES = [("chatter_x", "chatter_y"), ("flips_x", "flips_y")]
HEADER = ("| controller (variant) | seeds | Xdif (m) | Ydif (m) | JvX (m/s) | JvY (m/s) | "
          "chatter x; y (m/s per step) | sign flips x; y | seen when visible | bar |")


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


def table(names: list[str], kept: Path, variants: dict[str, dict],
          seeds: list[int] | None = None) -> list[str]:
    """The markdown lines of the table of `names` (header first); `variants` maps a variant's
    name to its set now, against which every kept seed of that name is checked."""
    chosen = {}
    perceptions, detectors = set(), set()
    for name in names:
        chosen[name] = seeds or kept_seeds(kept / name)
        if not chosen[name]:
            raise SystemExit(f"{kept / name}: no seed kept; run python -m research.td3_variant")
        for record in records(kept / name, chosen[name]):
            if name in variants and record["set"] != variants[name]:
                raise SystemExit(f"{kept / name}/seed{record['seed']} was run with another set "
                                 f"than {name} has now; run it again")
            perceptions.add(record["perception"])
            detectors.add(record.get("detector"))
    if len(perceptions) != 1:
        raise SystemExit(f"the variants were flown with different perceptions {perceptions}")
    perception = perceptions.pop()
    groups = sorted({tuple(s) for s in chosen.values()})
    for group in groups:
        detectors |= {r.get("detector") for r in records(kept / f"pd_{perception}", list(group))}
    if len(detectors) != 1:
        raise SystemExit(f"the seeds were flown with different detectors {detectors}")
    lines = [HEADER, "|" + "---|" * HEADER.count(" | ") + "---|"]
    for group in groups:
        pd_ = means(kept / f"pd_{perception}", list(group))
        lines.append(row("PD (kp 20, kd 2)", list(group), pd_, "-"))
        for name in names:
            if tuple(chosen[name]) == group:
                td3 = means(kept / name, list(group))
                lines.append(row(f"TD3, `{name}`", list(group), td3, bar_met(td3, pd_)))
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="+")
    parser.add_argument("--kept", type=Path, default=ROOT / "research/variants")
    parser.add_argument("--variants", type=Path, default=ROOT / "research/td3_variants.yaml")
    parser.add_argument("--seeds", type=int, nargs="+", help="these seeds of every variant")
    args = parser.parse_args()
    sets = {v["name"]: v["set"] for v in read_variants(args.variants)}
    print("\n".join(table(args.names, args.kept, sets, args.seeds)))


if __name__ == "__main__":
    main()
