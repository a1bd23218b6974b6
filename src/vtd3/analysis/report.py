"""results/report/reproduction.md: the comparison written up from the generated tables.

The prose lives in paper/report_template.md (Jinja2); everything this module hands it comes from
the config, the tables (metrics.csv, summary.csv and .md, claims.csv), paper/departures.yaml
and the provenance json files, so no number in the report is typed by hand.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jinja2
import pandas as pd
import yaml

from vtd3.analysis import timeline
from vtd3.analysis.claims import (
    FAILS,
    HOLDS,
    NOT_EVALUATED,
    PARTLY,
    UNDECIDED,
    VERDICTS,
    WORSE_PAIRS,
)
from vtd3.analysis.intervals import CANDIDATE, LABELS
from vtd3.analysis.matched import FRONT
from vtd3.analysis.tables import compared, interval_cell, markdown_table, num
from vtd3.config import Config
from vtd3.jobs import atomic_path
from vtd3.sim.trajectories import CarPath

# Titles of the figures the report can show, by file stem (the paper's numbering).
FIGURE_TITLES = {
    "fig07_dataset": "Fig. 7: samples of the rendered dataset, one per scenario",
    "fig08_detector_training": "Fig. 8: YOLOv8 losses and validation metrics per epoch",
    "fig09_detections": "Fig. 9: validation detections with confidences",
    "fig10_td3_training": "Fig. 10: TD3 training reward per episode and its moving average",
    "fig10_td3_paper_training": "Fig. 10 of the paper's TD3 (td3_paper): its training reward",
    "fig11_trajectories": "Fig. 11: the car's four trajectories (red) and the walls (gray)",
    "fig12_tracking": "Fig. 12: x, y, z, vx and vy over time; car red, TD3 blue, the paper's "
                      "TD3 purple, PD green (the tuned PD, where flown, orange)",
    "fig17_policy_map": "Fig. 17 (ours): each TD3 policy's command over (s1, s2)",
    "fig17_td3_paper_policy_map": "Fig. 17 (ours) of the paper's TD3 (td3_paper): each "
                                  "policy's command over (s1, s2)",
    "fig18_pd_front": "Fig. 18 (ours): PD's front per axis and trajectory, the hand PD and each "
                      "TD3 seed on it",
}
BAR_TITLE = "Fig. {n}: PD vs TD3 on the {trajectory} trajectory (mean ± std, dots: seeds)"
PACKAGES_SHOWN = ("vtd3", "torch", "ultralytics", "stable-baselines3", "gymnasium", "pybullet",
                  "snakemake", "numpy", "pandas", "matplotlib")
DEPARTURE_KEYS = {"topic", "paper", "ours", "reason", "when"}
DETECTOR_SETS = {"overall": "all", "unoccluded": "unoccluded",
                 "front_occluded": "front half occluded", "rear_occluded": "rear half occluded"}


@dataclass(frozen=True)
class Departure:
    """One way this reproduction differs from the paper; `when` limits it to configs whose
    dotted keys have the given values (e.g. {perception: oracle})."""

    topic: str
    paper: str
    ours: str
    reason: str
    when: Mapping[str, Any]


def load_departures(path: str | Path) -> list[Departure]:
    with open(path) as fh:
        raw = yaml.safe_load(fh) or []
    if not isinstance(raw, list):
        raise ValueError(f"{path}: expected a list of {{topic, paper, ours, reason}}")
    out = []
    for i, entry in enumerate(raw):
        missing = {"topic", "paper", "ours", "reason"} - set(entry)
        unknown = set(entry) - DEPARTURE_KEYS
        if missing or unknown:
            raise ValueError(f"{path} entry {i} ({entry.get('topic', '?')!r}): "
                             f"missing {sorted(missing)}, unknown {sorted(unknown)}")
        out.append(Departure(*(" ".join(str(entry[k]).split())
                               for k in ("topic", "paper", "ours", "reason")),
                             when=entry.get("when", {})))
    return out


def _lookup(config: Mapping[str, Any], dotted: str) -> Any:
    value: Any = config
    for key in dotted.split("."):
        if not isinstance(value, Mapping) or key not in value:
            raise KeyError(f"departure condition names {dotted!r}, which the config lacks")
        value = value[key]
    return value


def applies(departure: Departure, config: Mapping[str, Any]) -> bool:
    """A condition matches a value equal to it, or a list that contains it; {not: V} matches
    every other value (a weight that is on at any size: `td3.caps_spatial: {not: 0.0}`)."""
    for key, wanted in departure.when.items():
        value = _lookup(config, key)
        if isinstance(wanted, Mapping) and set(wanted) == {"not"}:
            if _matches(value, wanted["not"]):
                return False
        elif not _matches(value, wanted):
            return False
    return True


def _matches(value: Any, wanted: Any) -> bool:
    return value == wanted or (isinstance(value, list) and wanted in value)


@dataclass(frozen=True)
class Figure:
    path: Path
    title: str


def figure_title(path: str | Path) -> str:
    stem = Path(path).stem
    if stem in FIGURE_TITLES:
        return FIGURE_TITLES[stem]
    number, _, trajectory = stem.partition("_")
    if number.startswith("fig") and number[3:].isdigit():
        return BAR_TITLE.format(n=int(number[3:]), trajectory=trajectory.replace("_", " "))
    return stem.replace("_", " ")


def summarize_provenance(paths: Sequence[str | Path]) -> dict[str, Any]:
    """What the jobs of the run share (commit, config hash, platform, versions) and their total
    time; a value that differs between jobs is listed with all its variants."""
    records = [json.loads(Path(p).read_text()) for p in paths]
    if not records:
        raise ValueError("no provenance files given")

    def values(key: str) -> str:
        return ", ".join(sorted({str(r.get(key)) for r in records}))

    packages = {}
    for name in PACKAGES_SHOWN:
        found = sorted({r["packages"][name] for r in records if name in r.get("packages", {})})
        if found:
            packages[name] = ", ".join(found)
    return {
        "jobs": len(records),
        "git_commit": values("git_commit"),
        "config_hash": values("config_hash"),
        "python": values("python"),
        "platform": values("platform"),
        "packages": packages,
        "wall_time_s": sum(float(r.get("wall_time_s", 0.0)) for r in records),
    }


def setup(cfg: Config) -> dict[str, Any]:
    """The facts of the experiment the template's setup section states, from the config."""
    trajectories = []
    for name in (*cfg.evaluate, *cfg.heldout):
        traj = cfg.trajectories[name]
        path = CarPath(traj, cfg.vehicle)
        trajectories.append({"name": name, "legs": len(traj.waypoints) - 1,
                             "duration_s": path.duration, "top_speed": path.max_speed(),
                             "walls": len(traj.walls),
                             "role": "held out" if name in cfg.heldout else "evaluated"})
    return {"cfg": cfg, "trajectories": trajectories,
            "controllers": [LABELS.get(c, c) for c in cfg.controllers]}


def comparison(summary: pd.DataFrame) -> dict[str, Any]:
    """The headline of the comparison against each PD: on how many (trajectory, metric) pairs
    TD3's interval lies above zero (better), below it (worse) or holds it, and every pair where
    TD3 is not shown better."""
    if f"{CANDIDATE}_mean" not in summary:
        return {"available": False}
    rows = summary.to_dict("records")
    against = []
    for b in compared(summary):
        low, high = summary[f"ci_low_vs_{b}"], summary[f"ci_high_vs_{b}"]
        shown = ~(low > 0)
        table = pd.DataFrame({
            "trajectory": summary["trajectory"][shown],
            "metric": (summary["metric"] + " (" + summary["unit"] + ")")[shown],
            LABELS.get(b, b): [num(x) for x in summary[f"{b}_mean"][shown]],
            "TD3": [num(x) for x in summary[f"{CANDIDATE}_mean"][shown]],
            f"TD3 vs {LABELS.get(b, b)}": [interval_cell(r, b)
                                           for r, s in zip(rows, shown, strict=True) if s],
        })
        by_metric = summary.groupby("metric", sort=False)[f"improvement_pct_vs_{b}"].mean()
        against.append({
            "baseline": b, "label": LABELS.get(b, b), "pairs": len(summary),
            "better": int((low > 0).sum()), "worse": int((high < 0).sum()),
            "undecided": int((~(low > 0) & ~(high < 0)).sum()),
            "lower_mean": int((summary[f"improvement_pct_vs_{b}"] > 0).sum()),
            "not_better_table": markdown_table(table) if len(table) else "",
            "mean_by_metric": {m: f"{v:+.1f} %" for m, v in by_metric.items()},
        })
    return {"available": True, "against": against}


COMPARISON = ["controller", "baseline"]  # claims.csv's columns naming one comparison


def against(controller: object, baseline: object) -> str:
    """How the report names one comparison of claims.csv: 'TD3 (paper) against PD's front'."""
    return (f"{LABELS.get(str(controller), str(controller))} against "
            f"{LABELS.get(str(baseline), str(baseline))}")


def verdict_counts(claims: pd.DataFrame) -> dict[str, dict[str, int]]:
    """Per TD3 and baseline, how many claims have each verdict."""
    out = {}
    for (controller, baseline), rows in claims.groupby(COMPARISON, sort=False):
        per_claim = rows.drop_duplicates("claim")["verdict"]
        out[against(controller, baseline)] = {v: int((per_claim == v).sum()) for v in VERDICTS}
    return out


def claims_overview(claims: pd.DataFrame) -> str:
    """The verdict table: one line per claim, its id, source and verdict for each TD3 against
    each baseline."""
    first = claims.drop_duplicates([*COMPARISON, "claim"])
    order = list(dict.fromkeys(first["claim"]))
    table = pd.DataFrame({"claim": order,
                          "source": first.drop_duplicates("claim").set_index("claim")
                          .loc[order, "source"].tolist()})
    for (controller, baseline), rows in first.groupby(COMPARISON, sort=False):
        table[against(controller, baseline)] = rows.set_index("claim").loc[order,
                                                                           "verdict"].tolist()
    return markdown_table(table)


def verdict_table(claims: pd.DataFrame, baseline: str) -> str:
    """The report's opening table against one baseline: per check of each claim, the paper's
    number and, for each TD3, ours with its interval and the check's verdict ('' where no TD3
    was compared with `baseline`)."""
    rows = claims[claims["baseline"] == baseline]
    if rows.empty:
        return ""
    controllers = list(dict.fromkeys(rows["controller"]))
    first = rows[rows["controller"] == controllers[0]]
    table = pd.DataFrame({"claim": first["claim"].to_numpy(), "check": first["check"].to_numpy(),
                          "paper": first["paper"].to_numpy()})
    for controller in controllers:
        mine = rows[rows["controller"] == controller]
        label = LABELS.get(str(controller), str(controller))
        table[label] = [ours.split(WORSE_PAIRS)[0] for ours in mine["ours"]]
        table[f"{label}: verdict"] = mine["check_verdict"].to_numpy()
    return markdown_table(table)


def claims_context(claims: pd.DataFrame) -> list[dict[str, Any]]:
    """Per claim, its quote and note, and per TD3 and baseline its verdict and checks."""
    out = []
    for claim_id, rows in claims.groupby("claim", sort=False):
        first = rows.iloc[0]
        compared = []
        for (controller, baseline), checks in rows.groupby(COMPARISON, sort=False):
            table = checks[["check", "paper", "ours", "check_verdict"]].rename(
                columns={"check_verdict": "verdict", "ours": "ours (interval)"})
            compared.append({"label": against(controller, baseline),
                             "verdict": checks.iloc[0]["verdict"],
                             "checks": markdown_table(table)})
        out.append({"id": claim_id, "source": first["source"], "quote": first["quote"],
                    "note": "" if pd.isna(first["note"]) else first["note"],
                    "against": compared})
    return out


# The order in which the first paragraph lists the verdicts, and how it words them.
HEADLINE_VERDICTS = {HOLDS: "hold", PARTLY: "hold partly", FAILS: "do not hold",
                     UNDECIDED: "are undecided", NOT_EVALUATED: "are not evaluated"}


def headline(claims: pd.DataFrame, cfg: Config, seeds: int) -> str:
    """The report's first paragraph: against each PD, which claims hold, hold partly, do not
    hold or are undecided, each with the intervals its checks read (claims.csv's `ours`; a
    count over the 28 pairs without its list of the pairs TD3 is worse on, which the Claims
    check gives). A PD whose verdicts and intervals are all those of the PD before it (the
    search kept the hand gains) gets one sentence saying so instead of a copy. Where TD3's
    action corrects PD's command (td3.action residual), it says so first: that TD3 is not the
    paper's end-to-end policy."""
    if CANDIDATE not in cfg.controllers:
        return ("TD3 was not evaluated in this run, so none of the paper's claims is checked "
                "against a PD.")
    sentences, said = [], {}
    if cfg.td3.action == "residual":
        sentences.append(
            "TD3 here outputs a correction to the hand PD's command for the same state (at most "
            f"{cfg.td3.max_residual:g} Max on each axis, td3.action residual), not the command "
            "itself: the TD3 compared is PD with a learnt correction, not the paper's "
            "end-to-end policy (Departures).")
    for (controller, baseline), rows in claims.groupby(COMPARISON, sort=False):
        per_claim = rows.groupby("claim", sort=False)
        n = per_claim.ngroups
        parts = []
        for verdict, words in HEADLINE_VERDICTS.items():
            ids = [c for c, r in per_claim if r.iloc[0]["verdict"] == verdict]
            if not ids:
                continue
            if verdict == NOT_EVALUATED:
                parts.append(f"{len(ids)} {words} ({', '.join(ids)})")
                continue
            evidence = []
            for c in ids:
                checks = (ours.split(WORSE_PAIRS)[0] for ours in per_claim.get_group(c)["ours"])
                evidence.append(f"{c} ({'; '.join(checks)})")
            parts.append(f"{len(ids)} {words}: " + ", ".join(evidence))
        label = against(controller, baseline)
        body = "; ".join(parts)
        same = next((other for other, text in said.items() if text == body), None)
        if same is None:
            sentences.append(f"{label}: of the paper's {n} claims {body}.")
        else:
            sentences.append(f"{label}: every verdict and interval is the one of {same}.")
        said[label] = body
    b = cfg.report
    how = (f"Each interval is the {100 * b.confidence:g} % confidence interval of TD3's "
           f"improvement over that PD, a {b.bootstrap_method} bootstrap of the {seeds} seeds "
           "with each seed's two runs resampled as a pair; a claim holds when the lower bound "
           f"reaches the paper's number minus {b.tolerance_pp:g} points, holds partly when the "
           "interval lies above zero, does not hold when it lies below zero, and is undecided "
           "otherwise (Claims check, below).")
    if seeds < 2:
        how += " With one seed no interval is defined, so no claim can be decided."
    return " ".join(sentences) + " " + how


def detector_training(metrics_json: Path) -> dict[str, Any]:
    """The detector's validation metrics per scenario and its training cost (metrics.json of
    train_detector)."""
    metrics = json.loads(Path(metrics_json).read_text())
    rows = [{"validation set": label, "images": metrics[key]["images"],
             **{m: num(metrics[key][m]) for m in ("precision", "recall", "mAP50", "mAP50-95")}}
            for key, label in DETECTOR_SETS.items() if key in metrics]
    return {**metrics["training"], "table": markdown_table(pd.DataFrame(rows))}


def td3_training(csvs: Sequence[Path], provenances: Sequence[Path]) -> dict[str, Any]:
    """Per seed, how well the trained policy held the target at the end of training (mean |s1|,
    |s2| over the last QUALITY_WINDOW steps while the car was seen; 0 is on target) and what the
    training cost."""
    # Imported here: the rest of the report needs neither torch nor stable-baselines3.
    from vtd3.analysis.figures.training import read_training_log
    from vtd3.rl.training import QUALITY_WINDOW, training_summary

    rows = []
    for csv, prov in zip(csvs, provenances, strict=True):
        record = json.loads(Path(prov).read_text())
        # A training.csv cut short is refused with its name, not summarised over its head.
        summary = training_summary(read_training_log(csv, record["steps"]), QUALITY_WINDOW)
        seen = 1 - summary[f"last{QUALITY_WINDOW}_lost"] / QUALITY_WINDOW
        rows.append({"seed": record["seed"], "steps": record["steps"],
                     "perception": record["perception"],
                     "wall time (min)": f"{record['wall_time_s'] / 60:.1f}",
                     "car seen": f"{100 * seen:.1f} %",
                     "mean abs s1": num(summary[f"last{QUALITY_WINDOW}_abs_s1"]),
                     "mean abs s2": num(summary[f"last{QUALITY_WINDOW}_abs_s2"]),
                     "mean reward": num(summary["stage3_mean_reward"])})
    return {"window": QUALITY_WINDOW, "table": markdown_table(pd.DataFrame(rows))}


def box_noise_summary(model_json: Path, errors_csv: Path) -> dict[str, Any]:
    """The detector box noise the TD3 fast path trained with: how many validation cars it
    was fitted on, the share missed, and its std per quantity at three distances."""
    from vtd3.perception.box_noise import load_box_noise, noise_summary

    model = load_box_noise(model_json)
    summary = noise_summary(model, pd.read_csv(errors_csv))
    rows = [{"validation car": at["label"], "distance (m)": f"{at['distance_m']:.0f}",
             **{f"std {q} (px)": f"{at[f'std_{q}']:.2f}" for q in ("cx", "cy", "w", "h")}}
            for at in summary["at"]]
    bias = ", ".join(f"{q} {100 * model.errors[q].bias:+.1f} %" for q in ("cx", "cy", "w", "h"))
    return {"samples": model.samples, "miss_pct": f"{100 * model.miss_rate:.1f}",
            "bias": bias, "table": markdown_table(pd.DataFrame(rows))}


def job_costs(benchmarks: Mapping[str, Sequence[Path]], threads: Mapping[str, int],
              cores: int | None,
              cached: Mapping[str, Sequence[tuple[Path, Path]]] | None = None) -> dict[str, Any]:
    """Per rule, what its jobs cost, from their Snakemake benchmark files (a TSV row per job,
    wall time `s`, `cpu_time` in s and `max_rss` in MB): jobs, summed and largest wall time,
    summed CPU time and the largest resident memory, the costliest rule first. And the run's
    timeline on `cores` (vtd3.analysis.timeline), each rule's jobs holding `threads[rule]`,
    where `cores` is known.

    `cached`: the (provenance.json, log) of each job of the rules this run keeps in Snakemake's
    between-workflow cache, which have no benchmark file. A job that ran here costs its
    provenance's wall time (no CPU time or memory measured); one taken from the cache
    (timeline.from_cache) costs nothing in this run, and its rule's row says how many were."""
    rows = []
    for rule, paths in benchmarks.items():
        runs = pd.concat([pd.read_csv(path, sep="\t") for path in paths], ignore_index=True)
        # Snakemake writes "NA" for what it could not measure (a job too short to sample).
        cpu, rss = (pd.to_numeric(runs[c], errors="coerce") for c in ("cpu_time", "max_rss"))
        rows.append({"rule": rule, "jobs": len(paths), "wall (min)": runs["s"].sum() / 60,
                     "largest job (min)": runs["s"].max() / 60,
                     "CPU (min)": cpu.sum(min_count=1) / 60, "peak memory (MB)": rss.max()})
    taken: list[float] = []  # the wall times of the jobs taken from the cache, in s
    for rule, jobs in (cached or {}).items():
        fetched = [timeline.from_cache(p, log) for p, log in jobs]
        walls = [timeline.wall_time(p) for p, _ in jobs]
        taken += [w for w, f in zip(walls, fetched, strict=True) if f]
        here = [0.0 if f else w for w, f in zip(walls, fetched, strict=True)]
        label = f"{rule} ({sum(fetched)} from the cache)" if any(fetched) else rule
        rows.append({"rule": label, "jobs": len(jobs), "wall (min)": sum(here) / 60,
                     "largest job (min)": max(here, default=0.0) / 60,
                     "CPU (min)": float("nan"), "peak memory (MB)": float("nan")})
    table = pd.DataFrame(rows).sort_values("wall (min)", ascending=False, kind="stable")
    minutes = {c: (lambda x: "-" if pd.isna(x) else f"{float(x):.2f}")
               for c in ("wall (min)", "largest job (min)", "CPU (min)")}
    jobs = timeline.jobs_from_benchmarks(benchmarks, threads)
    jobs += timeline.jobs_from_provenance(cached or {}, threads)
    span = {} if cores is None else timeline.summary(jobs, cores)
    return {"jobs": int(table["jobs"].sum()), "wall_min": f"{table['wall (min)'].sum():.1f}",
            "table": markdown_table(table, {**minutes, "peak memory (MB)": num}),
            "cached": ({"rules": _words(list(cached)), "taken": len(taken),
                        "taken_min": f"{sum(taken) / 60:.1f}"} if cached else None),
            "cores": cores, **{key: f"{value:.1f}" for key, value in span.items()}}


def _words(names: Sequence[str]) -> str:
    """`a`, `a and b`, `a, b and c`."""
    return " and ".join(filter(None, [", ".join(names[:-1]), names[-1]]))


def _section(markdown: str) -> str:
    """A standalone markdown file as a report section: its title dropped, headings one down."""
    lines = markdown.strip().splitlines()
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    return "\n".join("#" + ln if ln.startswith("#") else ln for ln in lines).strip()


def render(template: str | Path, context: Mapping[str, Any]) -> str:
    env = jinja2.Environment(undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True, autoescape=False)
    return env.from_string(Path(template).read_text()).render(**context)


@dataclass(frozen=True)
class ReportInputs:
    template: Path
    departures: Path
    metrics_csv: Path
    summary_csv: Path
    summary_md: Path
    claims_csv: Path
    figures: Sequence[Path]
    provenance: Sequence[Path]
    detector_metrics: Path | None = None  # where the perception is yolo
    td3_training: Sequence[Path] = ()  # training.csv of each seed, where td3 runs
    td3_provenance: Sequence[Path] = ()  # and its provenance.json, in the same order
    box_noise: Path | None = None  # the fitted detector box noise, where TD3 trained with it
    box_errors: Path | None = None  # and the validation errors it was fitted on
    # Each rule's Snakemake benchmark files (one per job), the jobs behind the report.
    job_costs: Mapping[str, Sequence[Path]] = field(default_factory=dict)
    # The (provenance.json, log) of each job of the rules behind it that ran under Snakemake's
    # between-workflow cache (--cache), by rule: they have no benchmark file.
    cached_jobs: Mapping[str, Sequence[tuple[Path, Path]]] = field(default_factory=dict)
    job_threads: Mapping[str, int] = field(default_factory=dict)  # rules asking for more than 1
    cores: int | None = None  # the run's --cores; None: no timeline (jobs ran elsewhere)
    # Each TD3 against PD's front (matched.md), where a TD3 runs.
    matched_md: Path | None = None
    # Tables of targets outside rule all, once built: the perception ablation's markdown.
    ablation_perception: Path | None = None


def write_report(cfg: Config, inputs: ReportInputs, out: str | Path) -> None:
    """Render the report to `out` (atomically); figure links are relative to it."""
    out = Path(out)
    metrics = pd.read_csv(inputs.metrics_csv)
    summary = pd.read_csv(inputs.summary_csv)
    claims = pd.read_csv(inputs.claims_csv, keep_default_na=False)
    summary_md = inputs.summary_md.read_text()
    context = {
        "setup": setup(cfg),
        "runs": len(metrics),
        "seeds": sorted(metrics["seed"].unique().tolist()),
        "departures": [d for d in load_departures(inputs.departures) if applies(d, cfg.raw)],
        "summary_md": _section(summary_md),
        "headline": headline(claims, cfg, int(metrics["seed"].nunique())),
        "comparison": comparison(summary),
        "verdicts": verdict_counts(claims),
        "claims": claims_context(claims),
        "claims_overview": claims_overview(claims),
        "verdict_pd": verdict_table(claims, "pd"),
        "verdict_front": verdict_table(claims, FRONT),
        "labels": LABELS,
        "tolerance_pp": cfg.report.tolerance_pp,
        "figures": [Figure(Path(os.path.relpath(f, out.parent)), figure_title(f))
                    for f in inputs.figures],
        "provenance": summarize_provenance(inputs.provenance),
        "detector": (detector_training(inputs.detector_metrics)
                     if inputs.detector_metrics else None),
        "td3": (td3_training(inputs.td3_training, inputs.td3_provenance)
                if inputs.td3_training else None),
        "box_noise": (box_noise_summary(inputs.box_noise, inputs.box_errors)
                      if inputs.box_noise else None),
        "job_costs": (job_costs(inputs.job_costs, inputs.job_threads, inputs.cores,
                                inputs.cached_jobs)
                      if inputs.job_costs else None),
        "matched_md": _section(inputs.matched_md.read_text()) if inputs.matched_md else None,
        "ablation_perception": (_section(inputs.ablation_perception.read_text())
                                if inputs.ablation_perception else None),
    }
    with atomic_path(out) as tmp:
        tmp.write_text(render(inputs.template, context))

