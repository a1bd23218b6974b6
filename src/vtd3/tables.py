"""The comparison's tables (paper Section 4.3.3): one row per run, the mean and spread over seeds
of each metric, TD3's improvement over PD and, beside it, the paper's.

    metrics.csv            trajectory, controller, seed, the seven metrics and the command
                           diagnostics (metrics.DIAGNOSTICS; NaN where a run lacks them)
    summary.csv            trajectory x metric: n_seeds, {controller}_mean / _std, improvement_pct,
                           td3_better_seeds, paper_improvement_pct, paper_source
    improvement_range.csv  metric: our min / max / mean improvement over the paper's trajectories
                           (with the trajectory of each extreme) beside the paper's

summary.md also holds the TD3 quality bar: per trajectory, TD3's mean over seeds against PD's
(Xdif below PD's, Ydif at most 10 % above, JvX and JvY at most 25 % above, and the car seen
whenever at least half of it is visible as often as PD sees it, within a point).

The improvement is 100 (PD - TD3) / PD of the means over seeds: positive when TD3 is better.
`td3_better_seeds` counts the seeds on which TD3 is below PD, pairing the runs of one seed (the
same start jitter, and TD3 trained with that seed), so a mean carried by one seed shows up. The
standard deviation is the sample one (ddof = 1), undefined for a single seed.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from vtd3.claims import Improvements, PaperClaims
from vtd3.jobs import atomic_path
from vtd3.metrics import DIAGNOSTICS, METRICS

BASELINE, CANDIDATE = "pd", "td3"
UNITS = {"Xdif": "m", "Ydif": "m", "Zdif": "m", "JvX": "m/s", "JvY": "m/s",
         "JrmsX": "m/s^3", "JrmsY": "m/s^3"}
LABELS = {"pd": "PD", "pd_tuned": "PD (tuned)", "td3": "TD3"}


@dataclass(frozen=True)
class Run:
    trajectory: str
    controller: str
    seed: int


class MetricsFileError(ValueError):
    """A run's metrics json is missing, empty, not JSON or lacks a metric; the message names it."""


def _read_metrics_json(path: Path) -> dict[str, float]:
    """The metrics and diagnostics of one run's json. A metric must be a finite number (the
    metrics job writes one for every valid log); a diagnostic may be NaN (no sign flips to
    count, no visible frame) or absent (older runs), and is NaN then."""
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise MetricsFileError(f"metrics json {path} cannot be read: {err}") from err
    if not text.strip():
        raise MetricsFileError(f"metrics json {path} is empty")
    try:
        values = json.loads(text)
    except json.JSONDecodeError as err:
        raise MetricsFileError(f"metrics json {path} is not JSON (cut or damaged?): {err}") \
            from err
    if not isinstance(values, dict):
        raise MetricsFileError(f"metrics json {path} holds a {type(values).__name__}, not an "
                               "object of metric: value")
    missing = [m for m in METRICS if m not in values]
    if missing:
        raise MetricsFileError(f"metrics json {path} lacks {', '.join(missing)}")
    out = {}
    for key in (*METRICS, *DIAGNOSTICS):
        value = values.get(key, math.nan)
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not number or (key in METRICS and not math.isfinite(value)):
            wanted = "a finite number" if key in METRICS else "a number"
            raise MetricsFileError(f"metrics json {path}: {key} is {value!r}, not {wanted}")
        out[key] = float(value)
    return out


def read_metrics(runs: Sequence[tuple[Run, str | Path]]) -> pd.DataFrame:
    """metrics.csv from the metrics json of each run, in the order given; a missing, empty or
    damaged json raises MetricsFileError naming it."""
    rows = []
    for run, path in runs:
        values = _read_metrics_json(Path(path))
        rows.append({"trajectory": run.trajectory, "controller": run.controller,
                     "seed": run.seed, **values})
    if not rows:
        raise ValueError("no runs given for the metrics table")
    return pd.DataFrame(rows, columns=["trajectory", "controller", "seed", *METRICS,
                                       *DIAGNOSTICS])


def improvement(baseline: float, candidate: float) -> float:
    """100 (baseline - candidate) / baseline; NaN when the baseline is zero or missing."""
    if not baseline or math.isnan(baseline) or math.isnan(candidate):
        return math.nan
    return 100.0 * (baseline - candidate) / baseline


def _ordered(values: pd.Series) -> list[str]:
    return list(dict.fromkeys(values))


def summary_table(metrics: pd.DataFrame, paper: PaperClaims) -> pd.DataFrame:
    """One row per trajectory and metric; see the module docstring for the columns."""
    controllers = _ordered(metrics["controller"])
    both = BASELINE in controllers and CANDIDATE in controllers
    rows = []
    for trajectory in _ordered(metrics["trajectory"]):
        runs = metrics[metrics["trajectory"] == trajectory]
        by = {c: runs[runs["controller"] == c].set_index("seed").sort_index() for c in controllers}
        seeds = {c: tuple(t.index) for c, t in by.items()}
        if len(set(seeds.values())) != 1:
            raise ValueError(f"trajectory {trajectory!r}: the controllers ran different seeds "
                             f"{seeds}; the comparison pairs runs by seed")
        for metric in METRICS:
            row: dict[str, object] = {"trajectory": trajectory, "metric": metric,
                                      "unit": UNITS[metric],
                                      "n_seeds": len(by[controllers[0]])}
            for c in controllers:
                row[f"{c}_mean"] = by[c][metric].mean()
                row[f"{c}_std"] = by[c][metric].std(ddof=1)
            if both:
                row["improvement_pct"] = improvement(row[f"{BASELINE}_mean"],
                                                     row[f"{CANDIDATE}_mean"])
                row["td3_better_seeds"] = int(
                    (by[CANDIDATE][metric] < by[BASELINE][metric]).sum())
            else:
                row["improvement_pct"], row["td3_better_seeds"] = math.nan, pd.NA
            known = paper.per_trajectory.get((metric, trajectory))
            row["paper_improvement_pct"] = known.percent if known else math.nan
            row["paper_source"] = known.how if known else ""
            rows.append(row)
    out = pd.DataFrame(rows)
    out["td3_better_seeds"] = out["td3_better_seeds"].astype("Int64")
    return out


# The bar of issue 11 on TD3's mean over seeds: the largest ratio to PD's mean each metric may
# reach (Xdif strictly below), and how far the seen share may fall below PD's.
QUALITY_BAR = {"Xdif": 1.0, "Ydif": 1.10, "JvX": 1.25, "JvY": 1.25}
SEEN_SLACK = 0.01


def quality_bar(metrics: pd.DataFrame) -> pd.DataFrame:
    """One row per trajectory and check of the bar: TD3's and PD's means, the limit and
    whether TD3 meets it. Empty unless both controllers ran."""
    if not {BASELINE, CANDIDATE} <= set(metrics["controller"]):
        return pd.DataFrame(columns=["trajectory", "check", "pd", "td3", "limit", "met"])
    means = metrics.groupby(["trajectory", "controller"], sort=False).mean(numeric_only=True)
    rows = []
    for trajectory in _ordered(metrics["trajectory"]):
        pd_, td3 = means.loc[(trajectory, BASELINE)], means.loc[(trajectory, CANDIDATE)]
        for metric, ratio in QUALITY_BAR.items():
            limit = ratio * pd_[metric]
            met = td3[metric] < limit if ratio == 1.0 else td3[metric] <= limit
            rows.append({"trajectory": trajectory, "check": metric, "pd": pd_[metric],
                         "td3": td3[metric], "limit": limit, "met": bool(met)})
        limit = pd_["seen_visible"] - SEEN_SLACK
        rows.append({"trajectory": trajectory, "check": "seen_visible",
                     "pd": pd_["seen_visible"], "td3": td3["seen_visible"], "limit": limit,
                     "met": bool(td3["seen_visible"] >= limit)})
    return pd.DataFrame(rows)


def bar_markdown(bar: pd.DataFrame) -> str:
    if bar.empty:
        return "TD3 and PD did not both run: no bar to check.\n"
    rule = {**{m: f"< {r:g} x PD" if r == 1.0 else f"<= {r:g} x PD"
               for m, r in QUALITY_BAR.items()},
            "seen_visible": f">= PD - {SEEN_SLACK:g}"}
    show = pd.DataFrame({
        "trajectory": bar["trajectory"], "check": bar["check"],
        "rule": [rule[c] for c in bar["check"]],
        "PD": [num(x) for x in bar["pd"]], "TD3": [num(x) for x in bar["td3"]],
        "limit": [num(x) for x in bar["limit"]],
        "met": ["yes" if m else "**no**" for m in bar["met"]]})
    return (f"{int(bar['met'].sum())} of {len(bar)} checks met.\n\n"
            + markdown_table(show))


def improvements(summary: pd.DataFrame) -> Improvements:
    """Our improvement per (metric, trajectory), the input of the claims check."""
    return {(r.metric, r.trajectory): float(r.improvement_pct)
            for r in summary.itertuples(index=False)}


def improvement_range(summary: pd.DataFrame, paper: PaperClaims) -> pd.DataFrame:
    """Per metric, our min / max / mean improvement over the paper's trajectories (NaN unless all
    four ran with both controllers) beside the paper's min / max / average."""
    ours = improvements(summary)
    rows = []
    for metric in METRICS:
        vals = pd.Series({t: ours.get((metric, t), math.nan) for t in paper.trajectories})
        complete = not vals.isna().any()
        row: dict[str, object] = {
            "metric": metric,
            "min_pct": vals.min() if complete else math.nan,
            "min_trajectory": vals.idxmin() if complete else "",
            "max_pct": vals.max() if complete else math.nan,
            "max_trajectory": vals.idxmax() if complete else "",
            "mean_pct": vals.mean() if complete else math.nan,
        }
        r = paper.ranges.get(metric)
        row.update({
            "paper_min_pct": r.min.percent if r else math.nan,
            "paper_min_trajectory": r.min.trajectory if r else "",
            "paper_max_pct": r.max.percent if r else math.nan,
            "paper_max_trajectory": r.max.trajectory if r else "",
            "paper_mean_pct": r.average if r else math.nan,
        })
        rows.append(row)
    return pd.DataFrame(rows)


def num(x: object) -> str:
    """A metric value for a table: three significant digits, '-' when undefined."""
    return "-" if _missing(x) else f"{float(x):.3g}"  # type: ignore[arg-type]


def pct(x: object, digits: int = 1) -> str:
    """An improvement for a table, signed; the paper's with the two decimals it prints."""
    return "-" if _missing(x) else f"{float(x):+.{digits}f} %"  # type: ignore[arg-type]


def _missing(x: object) -> bool:
    return x is None or x is pd.NA or (isinstance(x, float) and math.isnan(x))


def markdown_table(df: pd.DataFrame,
                   formats: Mapping[str, Callable[[object], str]] | None = None) -> str:
    """A GitHub markdown table of `df`, each column through its formatter (str by default)."""
    formats = formats or {}
    header = "| " + " | ".join(map(str, df.columns)) + " |"
    rule = "|" + "|".join("---" for _ in df.columns) + "|"
    lines = [header, rule]
    for row in df.itertuples(index=False):
        cells = [formats.get(c, str)(v) for c, v in zip(df.columns, row, strict=True)]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def summary_markdown(summary: pd.DataFrame, controllers: Sequence[str]) -> str:
    """The summary as the report shows it: mean +- std per controller, then ours vs the paper."""
    show = pd.DataFrame({"trajectory": summary["trajectory"],
                         "metric": summary["metric"] + " (" + summary["unit"] + ")",
                         "seeds": summary["n_seeds"]})
    for c in controllers:
        show[LABELS.get(c, c)] = [
            f"{num(m)} ± {num(s)}" if not _missing(s) else num(m)
            for m, s in zip(summary[f"{c}_mean"], summary[f"{c}_std"], strict=True)]
    show["TD3 vs PD"] = [pct(x) for x in summary["improvement_pct"]]
    show["TD3 better (seeds)"] = [
        "-" if _missing(b) else f"{b}/{n}"
        for b, n in zip(summary["td3_better_seeds"], summary["n_seeds"], strict=True)]
    show["paper"] = [
        "-" if _missing(p) else pct(p, 2) + (" (derived)" if how == "derived" else "")
        for p, how in zip(summary["paper_improvement_pct"], summary["paper_source"],
                          strict=True)]
    return markdown_table(show)


def range_markdown(ranges: pd.DataFrame) -> str:
    def extreme(value: object, trajectory: object, digits: int = 1) -> str:
        return "-" if _missing(value) else f"{pct(value, digits)} ({trajectory})"

    show = pd.DataFrame({
        "metric": ranges["metric"],
        "ours: min": [extreme(v, t) for v, t in zip(ranges["min_pct"], ranges["min_trajectory"],
                                                    strict=True)],
        "paper: min": [extreme(v, t, 2) for v, t in zip(
            ranges["paper_min_pct"], ranges["paper_min_trajectory"], strict=True)],
        "ours: max": [extreme(v, t) for v, t in zip(ranges["max_pct"], ranges["max_trajectory"],
                                                    strict=True)],
        "paper: max": [extreme(v, t, 2) for v, t in zip(
            ranges["paper_max_pct"], ranges["paper_max_trajectory"], strict=True)],
        "ours: mean": [pct(v) for v in ranges["mean_pct"]],
        "paper: mean": [pct(v, 2) for v in ranges["paper_mean_pct"]],
    })
    return markdown_table(show)


def summary_document(summary: pd.DataFrame, ranges: pd.DataFrame,
                     controllers: Sequence[str], bar: pd.DataFrame) -> str:
    """summary.md: the tables with a line on how to read them."""
    return (
        "# Comparison summary\n\n"
        "Mean ± sample standard deviation over seeds. TD3 vs PD: 100 (PD - TD3) / PD of the "
        "means, positive when TD3 is better. TD3 better (seeds): seeds on which TD3 is below PD. "
        "Paper: the improvement the paper states for that trajectory (derived: four times its "
        "average minus the three it states).\n\n"
        + summary_markdown(summary, controllers)
        + "\n## Improvement over the paper's four trajectories\n\n"
        + range_markdown(ranges)
        + "\n## TD3 quality bar\n\n"
        "TD3's mean over seeds against PD's on each trajectory: Xdif below PD's, Ydif at most "
        "10 % above it, JvX and JvY at most 25 % above, and the car seen, whenever at least half "
        "of it is visible, as often as PD sees it (within a point).\n\n"
        + bar_markdown(bar)
    )


@dataclass(frozen=True)
class TableFiles:
    metrics_csv: Path
    summary_csv: Path
    summary_md: Path
    range_csv: Path


def write_tables(runs: Sequence[tuple[Run, str | Path]], paper: PaperClaims,
                 files: TableFiles) -> pd.DataFrame:
    """Write every table of the comparison, each atomically; return the summary."""
    metrics = read_metrics(runs)
    summary = summary_table(metrics, paper)
    ranges = improvement_range(summary, paper)
    for df, path in ((metrics, files.metrics_csv), (summary, files.summary_csv),
                     (ranges, files.range_csv)):
        with atomic_path(path) as tmp:
            df.to_csv(tmp, index=False)
    with atomic_path(files.summary_md) as tmp:
        tmp.write_text(summary_document(summary, ranges, _ordered(metrics["controller"]),
                                        quality_bar(metrics)))
    return summary
