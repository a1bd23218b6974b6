"""The perception ablation's table (target `ablation_perception`, not in rule all): what each
perception does to every controller's metrics, against the study's own perception.

    ablation_perception.csv  one row per (trajectory, controller, metric): unit, n_seeds, the
                             mean over seeds under each perception ({perception}_mean, the
                             study's first), then for each other perception p the paired change
                             from the study's: change_pct_{p}, ci_low_{p}, ci_high_{p} and
                             ci_note_{p} (why the interval is undefined, else empty)
    ablation_perception.md   the same as a markdown table, under a line on how to read it

The change is 100 (mean under p - mean under the reference) / mean under the reference: positive
when the metric grows under p, which is worse, every metric being an error or a roughness. A seed
fixes the drone's start and the TD3 policy whatever the perception, so the runs of one seed are a
pair, and the interval is the comparison tables' own (vtd3.analysis.intervals: scipy's bootstrap
of the seeds, paired), of the improvement 100 (reference - p) / reference, negated: the same
statistic read the other way, so its bounds are exactly those of that interval, swapped and negated.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from vtd3.analysis.intervals import (
    LABELS,
    Bootstrap,
    Interval,
    Paired,
    format_interval,
    pair_interval,
)
from vtd3.analysis.metrics import METRICS
from vtd3.analysis.tables import UNITS, Run, by_seed, markdown_table, num, read_metrics
from vtd3.jobs import atomic_path

# What each perception is, for the line above the markdown table.
PERCEPTIONS = {
    "oracle": "the box of the car's visible pixels, the ground truth",
    "yolo": "YOLOv8 + BoT-SORT, the paper's pipeline",
    "yolo_raw": "YOLOv8's best box of each frame, no tracker",
}


def read_ablation_metrics(runs: Sequence[tuple[str, Run, str | Path]]) -> pd.DataFrame:
    """The metrics of every (perception, run), the perception in the first column; a missing,
    empty or damaged json raises MetricsFileError naming it (tables.read_metrics)."""
    frames = []
    for perception in dict.fromkeys(p for p, _, _ in runs):
        mine = read_metrics([(run, path) for p, run, path in runs if p == perception])
        frames.append(mine.assign(perception=perception))
    if not frames:
        raise ValueError("no runs given for the perception ablation")
    table = pd.concat(frames, ignore_index=True)
    return table[["perception", *(c for c in table.columns if c != "perception")]]


def change_interval(reference: np.ndarray, other: np.ndarray, boot: Bootstrap,
                    reference_name: str) -> Interval:
    """100 (mean other - mean reference) / mean reference and its paired interval: the
    improvement's interval of vtd3.analysis.intervals, negated."""
    iv = pair_interval(Paired(reference, other), boot, baseline=f"perception {reference_name}")
    return Interval(-iv.estimate, -iv.high, -iv.low, iv.undefined)


def ablation_table(metrics: pd.DataFrame, reference: str, boot: Bootstrap) -> pd.DataFrame:
    """One row per (trajectory, controller, metric); see the module docstring for the columns.
    Every perception must have run the same seeds of each (trajectory, controller)."""
    found = list(dict.fromkeys(metrics["perception"]))
    if reference not in found:
        raise ValueError(f"no run under the reference perception {reference!r} (runs under "
                         f"{found}); every change is from it")
    perceptions = [reference, *(p for p in found if p != reference)]
    rows = []
    cases = metrics[["trajectory", "controller"]].drop_duplicates().itertuples(index=False)
    for trajectory, controller in cases:
        runs = metrics[(metrics["trajectory"] == trajectory)
                       & (metrics["controller"] == controller)]
        by = by_seed(runs, "perception", perceptions, f"{controller} on {trajectory!r}")
        for metric in METRICS:
            row: dict[str, object] = {"trajectory": trajectory, "controller": controller,
                                      "metric": metric, "unit": UNITS[metric],
                                      "n_seeds": len(by[reference])}
            for p in perceptions:
                row[f"{p}_mean"] = by[p][metric].mean()
            base = by[reference][metric].to_numpy(float)
            for p in perceptions[1:]:
                iv = change_interval(base, by[p][metric].to_numpy(float), boot, reference)
                row[f"change_pct_{p}"], row[f"ci_low_{p}"] = iv.estimate, iv.low
                row[f"ci_high_{p}"], row[f"ci_note_{p}"] = iv.high, iv.undefined
            rows.append(row)
    return pd.DataFrame(rows)


def _perceptions(table: pd.DataFrame) -> tuple[list[str], list[str]]:
    """(every perception, the reference first; the others) of an ablation table's columns."""
    every = [c.removesuffix("_mean") for c in table.columns if c.endswith("_mean")]
    return every, [c.removeprefix("change_pct_") for c in table.columns
                   if c.startswith("change_pct_")]


def ablation_markdown(table: pd.DataFrame, boot: Bootstrap) -> str:
    """ablation_perception.md: the table with its means and changes, and how to read it."""
    every, others = _perceptions(table)
    reference = every[0]
    show = pd.DataFrame({"trajectory": table["trajectory"],
                         "controller": [LABELS.get(c, c) for c in table["controller"]],
                         "metric": table["metric"] + " (" + table["unit"] + ")",
                         "seeds": table["n_seeds"]})
    for p in every:
        show[p] = [num(x) for x in table[f"{p}_mean"]]
    for p in others:
        show[f"{p} vs {reference}"] = [
            format_interval(Interval(float(v), float(lo), float(hi),
                                     "" if pd.isna(why) else str(why)))
            for v, lo, hi, why in zip(table[f"change_pct_{p}"], table[f"ci_low_{p}"],
                                      table[f"ci_high_{p}"], table[f"ci_note_{p}"],
                                      strict=True)]
    what = "; ".join(f"{p}: {PERCEPTIONS.get(p, p)}" for p in every)
    return (
        "# Perception ablation\n\n"
        f"Every controller on the evaluation trajectories under each perception ({what}); the "
        f"study's perception is {reference}. Each column of a perception is the mean over seeds. "
        f"p vs {reference}: 100 (p - {reference}) / {reference} of the means, positive when the "
        f"metric grows under p (worse), with its {100 * boot.confidence:g} % confidence "
        f"interval ({boot.method} bootstrap of the seeds, each seed's two runs resampled as a "
        f"pair, {boot.resamples} resamples, seed {boot.seed}; undefined with one seed). A seed "
        "fixes the drone's start and, for TD3, the policy it trained, under every perception.\n\n"
        + markdown_table(show)
    )


def write_ablation(runs: Sequence[tuple[str, Run, str | Path]], reference: str,
                   boot: Bootstrap, csv: Path, md: Path) -> pd.DataFrame:
    """Write ablation_perception.csv and .md, each atomically; return the table."""
    table = ablation_table(read_ablation_metrics(runs), reference, boot)
    with atomic_path(csv) as tmp:
        table.to_csv(tmp, index=False)
    with atomic_path(md) as tmp:
        tmp.write_text(ablation_markdown(table, boot))
    return table
