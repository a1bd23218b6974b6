"""The comparison's tables (paper Section 4.3.3): one row per run, the mean and spread over seeds
of each metric, TD3's improvement over each PD with its confidence interval and, beside it, the
paper's.

    metrics.csv            trajectory, controller, seed, the seven metrics, the car's own
                           smoothness (metrics.CAR_METRICS) and the command diagnostics
                           (metrics.DIAGNOSTICS; both NaN where a run lacks them), every run of
                           the evaluated and the held-out trajectories
    summary.csv            evaluated trajectory x metric: n_seeds, {controller}_mean / _std,
                           car (the car's own value of JvX, JvY, JrmsX or JrmsY on that
                           trajectory, what a perfect follower would score; NaN for the other
                           metrics and where the runs lack it) and,
                           for each PD baseline b (pd, pd_tuned) beside TD3:
                           improvement_pct_vs_b, ci_low_vs_b, ci_high_vs_b, ci_note_vs_b (why the
                           interval is undefined, else empty), td3_better_seeds_vs_b; the same
                           for the paper's TD3 where it ran, prefixed td3_paper_ (its seeds'
                           count td3_paper_better_seeds_vs_b); then
                           paper_improvement_pct, paper_source
    generalisation.csv     the same columns for the held-out trajectories (config `heldout`),
                           where there are any; the paper has no number for them
    improvement_range.csv  baseline x metric: our min / max / mean improvement over the paper's
                           trajectories (with the trajectory of each extreme), the mean's
                           interval, beside the paper's

summary.md also holds the TD3 quality bar: per trajectory, TD3's mean over seeds against the
hand PD's (Xdif below PD's, Ydif at most 10 % above, JvX and JvY at most 25 % above, and the car
seen whenever at least half of it is visible as often as PD sees it, within a point).

The improvement is 100 (PD - TD3) / PD of the means over seeds: positive when TD3 is better.
Its interval is scipy's bootstrap over the seeds, paired (vtd3.analysis.intervals says why this
statistic and this pairing). `td3_better_seeds` counts the seeds on which TD3 is below PD,
pairing the runs of one seed (the same start jitter, and TD3 trained with that seed), so a mean
carried by one seed shows up. The standard deviation is the sample one (ddof = 1), undefined for
a single seed, as is the interval.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from vtd3.analysis.claims import PaperClaims, baselines_of
from vtd3.analysis.intervals import (
    CANDIDATE,
    LABELS,
    Bootstrap,
    Interval,
    format_interval,
    interval,
    mean,
    pair_interval,
    paired_runs,
)
from vtd3.analysis.metrics import CAR_METRICS, DIAGNOSTICS, METRICS
from vtd3.config import TD3_CONTROLLERS
from vtd3.jobs import atomic_path, read_checked_csv

# The hand PD: the quality bar's reference.
BASELINE = "pd"
UNITS = {"Xdif": "m", "Ydif": "m", "Zdif": "m", "JvX": "m/s", "JvY": "m/s",
         "JrmsX": "m/s^3", "JrmsY": "m/s^3"}


@dataclass(frozen=True)
class Run:
    trajectory: str
    controller: str
    seed: int


class MetricsFileError(ValueError):
    """A run's metrics json is missing, empty, not JSON or lacks a metric; the message names it."""


def _read_metrics_json(path: Path) -> dict[str, float]:
    """The metrics, the car's and the diagnostics of one run's json. A metric must be a finite
    number (the metrics job writes one for every valid log); a car metric or a diagnostic may
    be NaN (no sign flips to count, no visible frame) or absent (older runs, the published
    ones among them), and is NaN then."""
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
    for key in (*METRICS, *CAR_METRICS, *DIAGNOSTICS):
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
                                       *CAR_METRICS, *DIAGNOSTICS])


def read_metrics_table(path: str | Path) -> pd.DataFrame:
    """metrics.csv as the tables job wrote it; a missing, empty or damaged file, or one without
    a metric, raises MetricsFileError naming it."""
    return read_checked_csv(path, "metrics table", ["trajectory", "controller", "seed",
                                                    *METRICS], MetricsFileError)


def _ordered(values: pd.Series) -> list[str]:
    return list(dict.fromkeys(values))


def compared(summary: pd.DataFrame) -> list[str]:
    """The PD baselines a summary compares TD3 with, in column order."""
    prefix = "improvement_pct_vs_"
    return [c.removeprefix(prefix) for c in summary.columns if c.startswith(prefix)]


def by_seed(runs: pd.DataFrame, column: str, names: Sequence[str],
            what: str) -> dict[str, pd.DataFrame]:
    """The runs of each of `names` in `column`, indexed by seed in order; a ValueError naming
    `what` unless all ran the same seeds, since every comparison pairs runs by seed."""
    by = {n: runs[runs[column] == n].set_index("seed").sort_index() for n in names}
    seeds = {n: tuple(t.index) for n, t in by.items()}
    if len(set(seeds.values())) != 1:
        raise ValueError(f"{what}: the {column}s ran different seeds {seeds}; the comparison "
                         "pairs runs by seed")
    return by


def car_value(runs: pd.DataFrame, metric: str) -> float:
    """The car's own value of `metric` on the runs of one trajectory: their mean, though every
    run drives the same car. NaN for a metric the car has none of (Xdif, Ydif, Zdif) and where
    the runs lack it (a metrics.csv of older runs)."""
    column = f"car_{metric}"
    return float(runs[column].mean()) if column in CAR_METRICS and column in runs else math.nan


def candidates_of(controllers: Sequence[str]) -> list[str]:
    """The TD3 controllers a summary compares with each PD: td3 always (its columns say "not
    both run" where it did not), then any other that ran (td3_paper)."""
    return [CANDIDATE, *(c for c in controllers if c in TD3_CONTROLLERS and c != CANDIDATE)]


def prefix(candidate: str) -> str:
    """The prefix of a TD3 controller's improvement columns: none for td3, whose columns the
    tables had first, `{candidate}_` for another."""
    return "" if candidate == CANDIDATE else f"{candidate}_"


def summary_table(metrics: pd.DataFrame, paper: PaperClaims, boot: Bootstrap) -> pd.DataFrame:
    """One row per trajectory and metric; see the module docstring for the columns."""
    controllers = _ordered(metrics["controller"])
    baselines = baselines_of(metrics)
    candidates = candidates_of(controllers)
    pairs = {(c, b): paired_runs(metrics, b, c) for c in candidates if c in controllers
             for b in baselines}
    rows = []
    for trajectory in _ordered(metrics["trajectory"]):
        runs = metrics[metrics["trajectory"] == trajectory]
        by = by_seed(runs, "controller", controllers, f"trajectory {trajectory!r}")
        for metric in METRICS:
            row: dict[str, object] = {"trajectory": trajectory, "metric": metric,
                                      "unit": UNITS[metric],
                                      "n_seeds": len(by[controllers[0]])}
            for c in controllers:
                row[f"{c}_mean"] = by[c][metric].mean()
                row[f"{c}_std"] = by[c][metric].std(ddof=1)
            row["car"] = car_value(runs, metric)
            for c in candidates:
                p = prefix(c)
                for b in baselines:
                    pair = pairs.get((c, b), {}).get((metric, trajectory))
                    iv = (pair_interval(pair, boot) if pair is not None
                          else Interval(math.nan, math.nan, math.nan, "not both run"))
                    row[f"{p}improvement_pct_vs_{b}"] = iv.estimate
                    row[f"{p}ci_low_vs_{b}"], row[f"{p}ci_high_vs_{b}"] = iv.low, iv.high
                    row[f"{p}ci_note_vs_{b}"] = iv.undefined
                    row[f"{c}_better_seeds_vs_{b}"] = (
                        int((pair.candidate < pair.baseline).sum()) if pair is not None
                        else pd.NA)
            known = paper.per_trajectory.get((metric, trajectory))
            row["paper_improvement_pct"] = known.percent if known else math.nan
            row["paper_source"] = known.how if known else ""
            rows.append(row)
    out = pd.DataFrame(rows)
    for c in candidates:
        for b in baselines:
            out[f"{c}_better_seeds_vs_{b}"] = out[f"{c}_better_seeds_vs_{b}"].astype("Int64")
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


def improvement_range(metrics: pd.DataFrame, paper: PaperClaims,
                      boot: Bootstrap) -> pd.DataFrame:
    """Per baseline and metric, our min / max / mean improvement over the paper's trajectories
    (NaN unless all four ran with TD3 and that baseline) and the mean's interval, the seeds
    resampled together over the four, beside the paper's min / max / average."""
    rows = []
    ran = CANDIDATE in set(metrics["controller"])
    for b in baselines_of(metrics):
        pairs = paired_runs(metrics, b) if ran else {}
        for metric in METRICS:
            found = [pairs.get((metric, t)) for t in paper.trajectories]
            complete = all(p is not None for p in found)
            row: dict[str, object] = {"baseline": b, "metric": metric}
            if complete:
                point = pd.Series({t: pair_interval(p, boot).estimate
                                   for t, p in zip(paper.trajectories, found, strict=True)})
                avg = interval(found, mean, boot)  # type: ignore[arg-type]
                row.update({"min_pct": point.min(), "min_trajectory": point.idxmin(),
                            "max_pct": point.max(), "max_trajectory": point.idxmax(),
                            "mean_pct": avg.estimate, "mean_ci_low": avg.low,
                            "mean_ci_high": avg.high, "mean_ci_note": avg.undefined})
            else:
                row.update({"min_pct": math.nan, "min_trajectory": "", "max_pct": math.nan,
                            "max_trajectory": "", "mean_pct": math.nan, "mean_ci_low": math.nan,
                            "mean_ci_high": math.nan, "mean_ci_note": "not all four ran"})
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


def interval_cell(summary_row: Mapping[str, object], baseline: str,
                  candidate: str = CANDIDATE) -> str:
    """A summary row's improvement of `candidate` over `baseline` with its interval, as the
    markdown shows it."""
    p = prefix(candidate)
    return format_interval(Interval(
        *(float(summary_row[f"{p}{k}_vs_{baseline}"])  # type: ignore[arg-type]
          for k in ("improvement_pct", "ci_low", "ci_high")),
        _note(summary_row[f"{p}ci_note_vs_{baseline}"])))


def _note(x: object) -> str:
    return "" if _missing(x) else str(x)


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


CAR_LABEL = "car (perfect follower)"
CAR_NOTE = (f"{CAR_LABEL}: the car's own JvX, JvY, JrmsX and JrmsY on that trajectory, its "
            "velocity the forward difference of its logged position: what a drone matching the "
            "car's velocity exactly would score, the floor beside the controllers' numbers.\n\n")


def _has_car(summary: pd.DataFrame) -> bool:
    """Whether the runs held the car's own metrics (older metrics jsons lack them)."""
    return "car" in summary and bool(summary["car"].notna().any())


def summary_markdown(summary: pd.DataFrame, controllers: Sequence[str],
                     paper: bool = True) -> str:
    """The summary as the report shows it: mean +- std per controller, the car's own value where
    the runs have it, TD3 against each PD with the interval and the seeds it wins, then (for the
    paper's trajectories) the paper's."""
    show = pd.DataFrame({"trajectory": summary["trajectory"],
                         "metric": summary["metric"] + " (" + summary["unit"] + ")",
                         "seeds": summary["n_seeds"]})
    for c in controllers:
        show[LABELS.get(c, c)] = [
            f"{num(m)} ± {num(s)}" if not _missing(s) else num(m)
            for m, s in zip(summary[f"{c}_mean"], summary[f"{c}_std"], strict=True)]
    if _has_car(summary):
        show[CAR_LABEL] = [num(x) for x in summary["car"]]
    rows = summary.to_dict("records")
    for c in candidates_of(controllers):
        for b in compared(summary):
            seeds = f"{c}_better_seeds_vs_{b}"
            if seeds not in summary:
                continue
            show[f"{LABELS.get(c, c)} vs {LABELS.get(b, b)}"] = [
                interval_cell(r, b, c) + ("" if _missing(r[seeds])
                                          else f" ({r[seeds]}/{r['n_seeds']})")
                for r in rows]
    if paper:
        show["paper"] = [
            "-" if _missing(p) else pct(p, 2) + (" (derived)" if how == "derived" else "")
            for p, how in zip(summary["paper_improvement_pct"], summary["paper_source"],
                              strict=True)]
    return markdown_table(show)


def range_markdown(ranges: pd.DataFrame) -> str:
    def extreme(value: object, trajectory: object, digits: int = 1) -> str:
        return "-" if _missing(value) else f"{pct(value, digits)} ({trajectory})"

    show = pd.DataFrame({
        "against": [LABELS.get(b, b) for b in ranges["baseline"]],
        "metric": ranges["metric"],
        "ours: min": [extreme(v, t) for v, t in zip(ranges["min_pct"], ranges["min_trajectory"],
                                                    strict=True)],
        "paper: min": [extreme(v, t, 2) for v, t in zip(
            ranges["paper_min_pct"], ranges["paper_min_trajectory"], strict=True)],
        "ours: max": [extreme(v, t) for v, t in zip(ranges["max_pct"], ranges["max_trajectory"],
                                                    strict=True)],
        "paper: max": [extreme(v, t, 2) for v, t in zip(
            ranges["paper_max_pct"], ranges["paper_max_trajectory"], strict=True)],
        "ours: mean": [format_interval(Interval(float(v), float(lo), float(hi), _note(why)))
                       for v, lo, hi, why in zip(ranges["mean_pct"], ranges["mean_ci_low"],
                                                 ranges["mean_ci_high"], ranges["mean_ci_note"],
                                                 strict=True)],
        "paper: mean": [pct(v, 2) for v in ranges["paper_mean_pct"]],
    })
    return markdown_table(show)


def how_to_read(boot: Bootstrap) -> str:
    """The line under the summary's title: what each column is and how its interval is drawn."""
    return (
        "Mean ± sample standard deviation over seeds. TD3 vs PD: 100 (PD - TD3) / PD of the "
        f"means, positive when TD3 is better, with its {100 * boot.confidence:g} % confidence "
        f"interval ({boot.method} bootstrap of the seeds, each seed's PD and TD3 runs resampled "
        f"as a pair, {boot.resamples} resamples, seed {boot.seed}; undefined with one seed), "
        "then in brackets the seeds on which TD3 is below that PD. PD is the hand-set gains; "
        "PD (tuned), where configured, the searched ones. Paper: the improvement the paper "
        "states for that trajectory (derived: four times its average minus the three it "
        "states).\n\n")


def summary_document(summary: pd.DataFrame, ranges: pd.DataFrame,
                     controllers: Sequence[str], bar: pd.DataFrame, boot: Bootstrap,
                     generalisation: pd.DataFrame | None = None) -> str:
    """summary.md: the tables with a line on how to read them; the held-out trajectories'
    table only where the config has some."""
    heldout = ""
    if generalisation is not None and len(generalisation):
        names = ", ".join(_ordered(generalisation["trajectory"]))
        heldout = ("\n## Generalisation: held-out trajectories\n\n"
                   f"Trajectories neither TD3's training nor the PD gain search saw ({names}); "
                   "the same columns as above, the paper has no number for them.\n\n"
                   + summary_markdown(generalisation, controllers, paper=False))
    return (
        "# Comparison summary\n\n"
        + how_to_read(boot)
        + (CAR_NOTE if _has_car(summary) else "")
        + summary_markdown(summary, controllers)
        + heldout
        + "\n## Improvement over the paper's four trajectories\n\n"
        "Ours: the smallest and largest improvement of the means over the four, and their "
        "average with its interval (the seeds resampled together over the four).\n\n"
        + range_markdown(ranges)
        + "\n## TD3 quality bar\n\n"
        "TD3's mean over seeds against the hand PD's on each trajectory: Xdif below PD's, Ydif "
        "at most 10 % above it, JvX and JvY at most 25 % above, and the car seen, whenever at "
        "least half of it is visible, as often as PD sees it (within a point).\n\n"
        + bar_markdown(bar)
    )


@dataclass(frozen=True)
class TableFiles:
    metrics_csv: Path
    summary_csv: Path
    summary_md: Path
    range_csv: Path
    generalisation_csv: Path | None = None  # where the config has held-out trajectories


def write_tables(runs: Sequence[tuple[Run, str | Path]], paper: PaperClaims, files: TableFiles,
                 boot: Bootstrap, heldout: Sequence[str] = ()) -> pd.DataFrame:
    """Write every table of the comparison, each atomically; return the summary of the
    evaluated (not held-out) trajectories."""
    metrics = read_metrics(runs)
    held = metrics["trajectory"].isin(list(heldout))
    if held.any() != (files.generalisation_csv is not None):
        raise ValueError(f"held-out runs {sorted(set(metrics['trajectory'][held]))} and a "
                         f"generalisation table {files.generalisation_csv} go together")
    evaluated = metrics[~held]
    if evaluated.empty:
        raise ValueError("no run of an evaluated trajectory; held-out ones stand beside them")
    summary = summary_table(evaluated, paper, boot)
    ranges = improvement_range(evaluated, paper, boot)
    generalisation = summary_table(metrics[held], paper, boot) if held.any() else None
    tables = [(metrics, files.metrics_csv), (summary, files.summary_csv),
              (ranges, files.range_csv)]
    if generalisation is not None:
        tables.append((generalisation, files.generalisation_csv))
    for df, path in tables:
        with atomic_path(path) as tmp:  # type: ignore[arg-type]
            df.to_csv(tmp, index=False)
    with atomic_path(files.summary_md) as tmp:
        tmp.write_text(summary_document(summary, ranges, _ordered(metrics["controller"]),
                                        quality_bar(evaluated), boot, generalisation))
    return summary
