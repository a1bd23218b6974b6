"""The reproduction report, rendered from small synthetic tables with the real template."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import pandas as pd
import pytest
from conftest import ROOT, config_with

from vtd3.analysis.ablation import write_ablation
from vtd3.analysis.claims import check_claims, claims_table, load_claims
from vtd3.analysis.intervals import Bootstrap
from vtd3.analysis.metrics import METRICS
from vtd3.analysis.report import (
    Departure,
    ReportInputs,
    applies,
    comparison,
    figure_title,
    load_departures,
    summarize_provenance,
    write_report,
)
from vtd3.analysis.tables import Run, TableFiles, write_tables

PAPER = load_claims(ROOT / "paper" / "claims.yaml")
FOUR = ["triangular", "square", "sawtooth", "square_wave"]
BOOT = Bootstrap(resamples=2000, confidence=0.95, seed=0)


def provenance(path: Path, commit: str, wall: float) -> Path:
    path.write_text(json.dumps({"git_commit": commit, "config_hash": "abc", "seed": 0,
                                "python": "3.11.7", "platform": "Linux",
                                "packages": {"numpy": "2.4.6"}, "wall_time_s": wall}))
    return path


def build_inputs(tmp_path: Path, controllers: dict[str, float], seeds: int = 1,
                 heldout: tuple[str, ...] = ()) -> ReportInputs:
    """Tables on the paper's four trajectories (and `heldout`): every metric of a controller is
    the given value, times 1 + seed / 10 on each seed (so every improvement is exact and its
    interval a point), except TD3's Zdif on the square, which is worse than PD's."""
    runs = []
    for trajectory in [*FOUR, *heldout]:
        for controller, value in controllers.items():
            for seed in range(seeds):
                values = {m: value * (1 + seed / 10) for m in METRICS}
                if controller == "td3" and trajectory == "square":
                    values["Zdif"] = 3.0 * (1 + seed / 10)
                path = tmp_path / f"{trajectory}_{controller}_{seed}.json"
                path.write_text(json.dumps(values))
                runs.append((Run(trajectory, controller, seed), path))
    files = TableFiles(*(tmp_path / n for n in ("metrics.csv", "summary.csv", "summary.md",
                                                "range.csv")),
                       generalisation_csv=tmp_path / "generalisation.csv" if heldout else None)
    write_tables(runs, PAPER, files, BOOT, heldout)
    claims_csv = tmp_path / "claims.csv"
    claims_table(check_claims(PAPER, pd.read_csv(files.metrics_csv), 5.0, BOOT)).to_csv(
        claims_csv, index=False)
    figures = tmp_path / "figures"
    figures.mkdir()
    pngs = [figures / f"{name}.png" for name in ("fig11_trajectories", "fig14_square")]
    for png in pngs:
        png.write_bytes(b"")
    return ReportInputs(
        template=ROOT / "paper" / "report_template.md",
        departures=ROOT / "paper" / "departures.yaml",
        metrics_csv=files.metrics_csv, summary_csv=files.summary_csv,
        summary_md=files.summary_md, claims_csv=claims_csv, figures=pngs,
        provenance=[provenance(tmp_path / "a.json", "c0ffee", 2.0),
                    provenance(tmp_path / "b.json", "c0ffee", 3.5)],
    )


@pytest.fixture(scope="module")
def report_cfg():
    return config_with(controllers=["pd", "td3"], seeds=[0])


def test_report_states_the_comparison_from_the_tables(tmp_path, report_cfg):
    inputs = build_inputs(tmp_path, {"pd": 2.0, "td3": 1.5}, seeds=5)
    out = tmp_path / "report" / "reproduction.md"
    write_report(report_cfg, inputs, out)
    text = out.read_text()
    flat = " ".join(text.split())
    assert "{{" not in text and "{%" not in text
    # 27 of 28 pairs improve by 25 % on every seed; TD3's worse Zdif on the square is named with
    # its numbers and its (point) interval.
    assert ("Against PD, TD3's improvement has its interval above zero in 27 of the 28 "
            "(trajectory, metric) pairs, below zero in 1, and holds zero in 0") in flat
    assert "| square | Zdif (m) | 2.4 | 3.6 | -50.0 % [-50.0, -50.0] |" in text
    assert "Zdif +6.2 %" in text  # its mean improvement: (25 + 25 + 25 - 50) / 4
    # The summary table is the generated one, verbatim.
    body = inputs.summary_md.read_text().split("\n", 1)[1].strip().splitlines()
    assert all(line in text for line in body if line.startswith("|"))
    # Verdicts, counted from claims.csv: 25 % everywhere passes no min/max/mean of the paper's.
    claims = pd.read_csv(inputs.claims_csv).drop_duplicates("claim")
    counts = claims["verdict"].value_counts()
    assert (f"TD3 against PD: {counts.get('holds', 0)} hold, {counts.get('partly', 0)} hold "
            "partly") in flat
    assert "### abstract-outperforms (Abstract)" in text
    assert "TD3 against PD: **partly**." in text
    # The report opens with the verdict table: per check, the paper's number, ours, verdict.
    opening = text.split("\n\n")[2]
    assert opening.startswith("| claim | check | paper | TD3 | TD3: verdict |")
    row = claims[claims["claim"] == "abstract-xy-error"].iloc[0]
    assert f"| abstract-xy-error | {row['check']} | {row['paper']} |" in opening
    assert "worse: Zdif square -50.0 % [-50.0, -50.0]" in text
    # Departures that apply to this config, figure links relative to the report, provenance.
    for departure in load_departures(inputs.departures):
        assert (f"**{departure.topic}.**" in text) == applies(departure, report_cfg.raw)
    assert "![Fig. 14: PD vs TD3 on the square trajectory" in text
    assert "(../figures/fig14_square.png)" in text
    assert "Jobs with a provenance record: 2, 6 s of job time" in text
    assert "Git commit: `c0ffee`" in text


def first_paragraph(text: str) -> str:
    """The report's first paragraph of prose, after its title and the verdict tables."""
    blocks = text.split("\n\n")[1:]
    prose = next(b for b in blocks if not b.startswith(("**The ", "|")))
    return " ".join(prose.split())


def report_of_both_pds(tmp_path, means: dict[str, float]):
    """(report text, inputs) of a five-seed report of pd, pd_tuned and td3 with these means."""
    cfg = config_with(controllers=["pd", "pd_tuned", "td3"], seeds=[0, 1, 2, 3, 4])
    inputs = build_inputs(tmp_path, means, seeds=5)
    out = tmp_path / "reproduction.md"
    write_report(cfg, inputs, out)
    return out.read_text(), inputs


def test_the_first_paragraph_says_which_claims_hold_against_which_pd(tmp_path):
    # TD3 60 % below the hand PD, 20 % below the tuned one (Zdif on the square: worse than both).
    text, inputs = report_of_both_pds(tmp_path, {"pd": 5.0, "pd_tuned": 2.5, "td3": 2.0})
    first = first_paragraph(text)
    claims = pd.read_csv(inputs.claims_csv)
    for baseline, label in (("pd", "PD"), ("pd_tuned", "PD (tuned)")):
        verdicts = claims[claims["baseline"] == baseline].drop_duplicates("claim")
        sentence = first.split(f"TD3 against {label}: of the paper's {len(PAPER.claims)} "
                               "claims ", 1)[1].split(". ", 1)[0]
        counts = verdicts["verdict"].value_counts()
        words = {"holds": "hold", "partly": "hold partly", "does not hold": "do not hold"}
        for verdict, n in counts.items():
            first_id = verdicts[verdicts["verdict"] == verdict]["claim"].iloc[0]
            assert f"{n} {words[verdict]}: {first_id} (" in sentence, (baseline, verdict)
        for claim in verdicts["claim"]:
            assert f"{claim} (" in sentence, (baseline, claim)
    # 60 % passes every number of the paper but Zdif's, 20 % none; against both PDs the
    # square's Zdif is worse, so its claim does not hold against the tuned one.
    assert "TD3 against PD: of the paper's 18 claims 12 hold: abstract-outperforms (" in first
    assert "TD3 against PD (tuned): of the paper's 18 claims 17 hold partly: " in first
    assert "1 do not hold: square-altitude (Zdif -20.0 % [-20.0, -20.0];" in first
    # The intervals are claims.csv's, e.g. the square wave's Xdif against each PD.
    assert "square-wave-occlusion (+60.0 % [+60.0, +60.0]; +60.0 % [+60.0, +60.0])" in first
    assert "square-wave-occlusion (+20.0 % [+20.0, +20.0]; +20.0 % [+20.0, +20.0])" in first
    assert "95 % confidence interval" in first and "BCa bootstrap of the 5 seeds" in first


def test_the_first_paragraph_counts_the_worse_pairs_and_says_a_same_pd_once(tmp_path):
    # The search kept the hand gains: both PDs fly alike, TD3 is 50 % worse than each.
    text, _ = report_of_both_pds(tmp_path, {"pd": 2.0, "pd_tuned": 2.0, "td3": 3.0})
    first = first_paragraph(text)
    assert "abstract-outperforms (better on 0 of 28, worse on 28, undecided on 0)" in first
    assert "worse: Xdif" not in first  # the pairs are listed in the Claims check
    assert ("TD3 against PD (tuned): every verdict and interval is the one of TD3 against PD."
            in first)
    assert first.count("of the paper's 18 claims") == 1
    claims = text.split("## Claims check", 1)[1]
    assert "worse: Xdif triangular -50.0 % [-50.0, -50.0]" in claims


def test_the_first_paragraph_says_when_td3_corrects_pd(tmp_path):
    inputs = build_inputs(tmp_path, {"pd": 2.0, "td3": 1.5}, seeds=5)
    paragraphs = {}
    for action in ("absolute", "residual"):
        cfg = config_with(controllers=["pd", "td3"], seeds=[0, 1, 2, 3, 4],
                          td3={"action": action, "max_residual": 0.25})
        out = tmp_path / f"{action}.md"
        write_report(cfg, inputs, out)
        paragraphs[action] = first_paragraph(out.read_text())
    assert paragraphs["residual"].startswith(
        "TD3 here outputs a correction to the hand PD's command for the same state (at most "
        "0.25 Max on each axis")
    assert "correction" not in paragraphs["absolute"]
    assert paragraphs["residual"].endswith(paragraphs["absolute"])


def test_with_one_seed_the_first_paragraph_says_nothing_is_decided(tmp_path, report_cfg):
    inputs = build_inputs(tmp_path, {"pd": 2.0, "td3": 1.5})
    out = tmp_path / "reproduction.md"
    write_report(report_cfg, inputs, out)
    first = first_paragraph(out.read_text())
    assert f"TD3 against PD: of the paper's {len(PAPER.claims)} claims {len(PAPER.claims)} are " \
        "undecided: abstract-outperforms (better on 0 of 28, worse on 0, undecided on 28)" in first
    assert "With one seed no interval is defined, so no claim can be decided." in first


def test_held_out_trajectories_are_in_the_setup_and_their_own_table(tmp_path):
    overlay = {"trajectories": {"loop": {"waypoints": [[30, 100], [60, 130], [30, 160]]}},
               "heldout": ["loop"], "controllers": ["pd", "td3"], "seeds": [0, 1]}
    cfg = config_with(**overlay)
    inputs = build_inputs(tmp_path, {"pd": 2.0, "td3": 1.0}, seeds=2, heldout=("loop",))
    out = tmp_path / "reproduction.md"
    write_report(cfg, inputs, out)
    text = out.read_text()
    assert "| loop | held out | 2 |" in text and "| square | evaluated | 4 |" in text
    assert "### Generalisation: held-out trajectories" in text
    assert ("| loop | Xdif (m) | 2 | 2.1 ± 0.141 | 1.05 ± 0.0707 | +50.0 % [+50.0, +50.0] (2/2) "
            "|") in text


def test_report_shows_the_perception_ablation_once_built(tmp_path, report_cfg):
    """The table of target ablation_perception (outside rule all) is a section of the report
    where the report job got it (workflow/rules/report_common.smk: once built), verbatim."""
    inputs = build_inputs(tmp_path, {"pd": 2.0, "td3": 1.5})
    runs = []
    for perception, value in {"yolo": 2.0, "yolo_raw": 3.0}.items():
        for seed in (0, 1):
            path = tmp_path / f"ablation_{perception}_{seed}.json"
            path.write_text(json.dumps({m: value * (1 + seed / 10) for m in METRICS}))
            runs.append((perception, Run("square", "pd", seed), path))
    md = tmp_path / "ablation_perception.md"
    write_ablation(runs, "yolo", BOOT, tmp_path / "ablation_perception.csv", md)
    without, with_table = tmp_path / "without.md", tmp_path / "with.md"
    write_report(report_cfg, inputs, without)
    write_report(report_cfg, dataclasses.replace(inputs, ablation_perception=md), with_table)
    assert "Perception ablation" not in without.read_text()
    text = with_table.read_text()
    assert "### Perception ablation" in text
    assert "| square | PD | Xdif (m) | 2 | 2.1 | 3.15 | +50.0 % [+50.0, +50.0] |" in text
    assert all(line in text for line in md.read_text().splitlines() if line.startswith("|"))


def test_report_states_the_training_outcomes(tmp_path, report_cfg):
    """The detector's validation metrics and, per seed, TD3's last-200-step tracking error are
    taken from the training outputs: |s| over the steps where the car was seen."""
    metrics = {"overall": {"images": 40, "precision": 0.98, "recall": 0.95, "mAP50": 0.93,
                           "mAP50-95": 0.64},
               "training": {"epochs": 22, "seconds_per_epoch": 75.0, "threads": 2,
                            "train_seconds": 1650.0}}
    detector = tmp_path / "metrics.json"
    detector.write_text(json.dumps(metrics))
    steps = 300
    s1 = [0.5] * (steps - 200) + [0.1, -0.2] * 100   # last 200: mean |s1| 0.15
    log = pd.DataFrame({"step": range(steps), "stage": [1] * 100 + [3] * 200, "episode": 0,
                        "reward": 1.0, "s1": s1, "s2": -0.3, "detected": True})
    log.loc[steps - 1, ["s1", "s2", "detected", "reward"]] = [float("nan"), float("nan"),
                                                               False, -50.0]
    csv = tmp_path / "training.csv"
    log.to_csv(csv, index=False)
    prov = tmp_path / "provenance.json"
    prov.write_text(json.dumps({"seed": 7, "steps": steps, "perception": "yolo",
                                "wall_time_s": 900.0}))
    inputs = dataclasses.replace(build_inputs(tmp_path, {"pd": 2.0, "td3": 1.5}),
                                 detector_metrics=detector, td3_training=[csv],
                                 td3_provenance=[prov])
    out = tmp_path / "reproduction.md"
    write_report(report_cfg, inputs, out)
    text = out.read_text()
    flat = " ".join(text.split())
    assert "trained 22 epochs at 416 px in 27.5 min (75.0 s an epoch, 2 CPU threads)" in flat
    assert "| all | 40 | 0.98 | 0.95 | 0.93 | 0.64 |" in text
    # 199 seen steps: |s1| alternates 0.1 / 0.2 and ends on 0.1 -> (100 * 0.1 + 99 * 0.2) / 199.
    mean_s1 = (100 * 0.1 + 99 * 0.2) / 199
    mean_reward = (199 - 50) / 200  # stage 3
    assert f"| 7 | 300 | yolo | 15.0 | 99.5 % | {mean_s1:.3g} | 0.3 | {mean_reward:.3g} |" in text


def test_report_states_what_each_rule_cost_from_its_benchmark_files(tmp_path, report_cfg):
    """Per rule: jobs, summed and largest wall time, summed CPU time, largest memory, the
    costliest rule first; a value Snakemake could not measure ("NA") is left out of the sums."""
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"

    def bench(name: str, seconds: float, rss: str, cpu: str) -> Path:
        path = tmp_path / f"{name}.tsv"
        path.write_text(header + f"{seconds}\t0:00:00\t{rss}\t0\t0\t0\t0\t0\t0\t{cpu}\n")
        return path

    costs = {"tables": [bench("tables", 3.0, "NA", "NA")],
             "rollout": [bench("r0", 60.0, "400.5", "57.0"), bench("r1", 120.0, "512.25", "111.0")]}
    # Both rollouts start at t = 0 and the tables once both ended: 123 s on two cores, of which
    # the jobs held 183 core-seconds.
    for path, end in ((costs["rollout"][0], 60.0), (costs["rollout"][1], 120.0),
                      (costs["tables"][0], 123.0)):
        os.utime(path, (end, end))
    inputs = dataclasses.replace(build_inputs(tmp_path, {"pd": 2.0, "td3": 1.5}),
                                 job_costs=costs, cores=2)
    out = tmp_path / "reproduction.md"
    write_report(report_cfg, inputs, out)
    text = out.read_text()
    assert "(3 jobs, 3.0 min of job wall time in all;" in " ".join(text.split())
    rows = [line for line in text.splitlines() if line.startswith(("| rollout", "| tables"))]
    assert rows == ["| rollout | 2 | 3.00 | 2.00 | 2.80 | 512 |",
                    "| tables | 1 | 0.05 | 0.05 | - | - |"]
    # 2 x 123 - 183 = 63 core-seconds idle, all of them in the first 10 min.
    flat = " ".join(text.split())
    assert ("its jobs spanned 2.0 min on 2 cores and held 3.0 core-minutes of them, leaving "
            "**1.1 idle core-minutes**, 1.1 of them in the first 10.0 min.") in flat


def cached_job(tmp_path: Path, name: str, wall: float, end: float, log: str) -> tuple[Path, Path]:
    """A job of a rule under Snakemake's between-workflow cache: its provenance.json a link into
    the cache folder (written at `end`), and its log, `log` in it (empty: taken from the cache,
    Snakemake's own empty log)."""
    entry = tmp_path / "cache" / f"{name}_provenance.json"
    entry.parent.mkdir(exist_ok=True)
    entry.write_text(json.dumps({"wall_time_s": wall}))
    os.utime(entry, (end, end))
    link, log_file = tmp_path / f"{name}.provenance.json", tmp_path / f"{name}.log"
    link.symlink_to(entry)
    log_file.write_text(log)
    return link, log_file


def test_report_times_cached_jobs_by_their_provenance_and_those_taken_from_the_cache_as_free(
        tmp_path, report_cfg):
    """Under --cache a cached rule has no benchmark file: a job that ran here costs its
    provenance's wall time (no CPU or memory), one taken from the cache (its log empty) costs
    nothing in this run and its row says so; the timeline places the first and leaves the
    second out."""
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    tables = tmp_path / "tables.tsv"
    tables.write_text(header + "30.0\t0:00:30\t100\t0\t0\t0\t0\t0\t0\t29.0\n")
    os.utime(tables, (150.0, 150.0))
    cached = {"train_td3": [cached_job(tmp_path, "td3", 90.0, 120.0, "trained\n"),
                            cached_job(tmp_path, "td3_paper", 600.0, 5.0, "")],
              "render_dataset": [cached_job(tmp_path, "dataset", 240.0, 7.0, "")]}
    inputs = dataclasses.replace(build_inputs(tmp_path, {"pd": 2.0, "td3": 1.5}),
                                 job_costs={"tables": [tables]}, cached_jobs=cached, cores=1)
    out = tmp_path / "reproduction.md"
    write_report(report_cfg, inputs, out)
    text = out.read_text()
    rows = [line for line in text.splitlines()
            if line.startswith(("| tables", "| train_td3", "| render_dataset"))]
    assert rows == ["| train_td3 (1 from the cache) | 2 | 1.50 | 1.50 | - | - |",
                    "| tables | 1 | 0.50 | 0.50 | 0.48 | 100 |",
                    "| render_dataset (1 from the cache) | 1 | 0.00 | 0.00 | - | - |"]
    flat = " ".join(text.split())
    assert "(4 jobs, 2.0 min of job wall time in all;" in flat
    assert ("The jobs of train_td3 and render_dataset ran under Snakemake's between-workflow cache "
            "(`--cache`)") in flat
    assert ("the 2 taken from the cache (their outputs links into the cache folder, their logs "
            "left empty) cost nothing in this run: they took 14.0 min where they were made, and "
            "the timeline leaves them out.") in flat
    # The training from 30 s to 120 s, the tables from 120 s to 150 s: 2 min on one core, busy.
    assert ("its jobs spanned 2.0 min on 1 cores and held 2.0 core-minutes of them, leaving "
            "**0.0 idle core-minutes**") in flat


def test_report_without_a_cached_rule_says_nothing_of_the_cache(tmp_path, report_cfg):
    inputs = build_inputs(tmp_path, {"pd": 2.0, "td3": 1.5})
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    tables = tmp_path / "tables.tsv"
    tables.write_text(header + "30.0\t0:00:30\t100\t0\t0\t0\t0\t0\t0\t29.0\n")
    out = tmp_path / "reproduction.md"
    write_report(report_cfg, dataclasses.replace(inputs, job_costs={"tables": [tables]}), out)
    assert "between-workflow cache" not in out.read_text()

def test_report_without_td3_says_so(tmp_path):
    cfg = config_with(controllers=["pd"], seeds=[0])
    inputs = build_inputs(tmp_path, {"pd": 2.0})
    out = tmp_path / "reproduction.md"
    write_report(cfg, inputs, out)
    text = out.read_text()
    assert "**TD3 was not evaluated in this run**" in text
    assert f"0 do not hold, 0 undecided, {len(PAPER.claims)} not evaluated" in text
    assert first_paragraph(text) == ("TD3 was not evaluated in this run, so none of the "
                                     "paper's claims is checked against a PD.")


def test_comparison_lists_exactly_the_pairs_td3_is_not_shown_to_win():
    summary = pd.DataFrame({
        "trajectory": ["a", "a", "b"], "metric": ["Xdif", "Ydif", "Xdif"], "unit": ["m"] * 3,
        "pd_mean": [1.0, 1.0, 2.0], "td3_mean": [0.5, 1.0, 3.0],
        "improvement_pct_vs_pd": [50.0, 0.0, -50.0], "ci_low_vs_pd": [40.0, -5.0, -60.0],
        "ci_high_vs_pd": [60.0, 5.0, -40.0], "ci_note_vs_pd": ["", "", ""]})
    result = comparison(summary)["against"][0]
    assert (result["better"], result["worse"], result["undecided"], result["pairs"]) == \
        (1, 1, 1, 3)
    rows = [ln for ln in result["not_better_table"].splitlines()[2:]]
    assert rows == ["| a | Ydif (m) | 1 | 1 | +0.0 % [-5.0, +5.0] |",
                    "| b | Xdif (m) | 2 | 3 | -50.0 % [-60.0, -40.0] |"]
    assert result["mean_by_metric"] == {"Xdif": "+0.0 %", "Ydif": "+0.0 %"}
    assert comparison(summary.drop(columns="td3_mean")) == {"available": False}


def test_departures_file_and_conditions(tmp_path):
    departures = load_departures(ROOT / "paper" / "departures.yaml")
    topics = [d.topic for d in departures]
    assert {"Simulator", "Flight controller", "Third wall of the square-wave trajectory",
            "Camera", "Trajectory geometry", "Ydif", "Seeds and spread"} <= set(topics)
    assert all(d.paper and d.ours and d.reason for d in departures)
    oracle = Departure("t", "p", "o", "r", {"perception": "oracle"})
    assert applies(oracle, {"perception": "oracle"})
    assert not applies(oracle, {"perception": "yolo"})
    assert applies(Departure("t", "p", "o", "r", {"controllers": "td3"}),
                   {"controllers": ["pd", "td3"]})
    assert applies(Departure("t", "p", "o", "r", {"report.publish": True}),
                   {"report": {"publish": True}})
    caps = Departure("t", "p", "o", "r", {"td3.caps_spatial": {"not": 0.0}})
    assert applies(caps, {"td3": {"caps_spatial": 0.1}})
    assert applies(caps, {"td3": {"caps_spatial": 1.0}})
    assert not applies(caps, {"td3": {"caps_spatial": 0.0}})
    with pytest.raises(KeyError, match="camera.zoom"):
        applies(Departure("t", "p", "o", "r", {"camera.zoom": 2}), {"camera": {}})
    bad = tmp_path / "departures.yaml"
    bad.write_text("- {topic: x, paper: y, ours: z}\n")
    with pytest.raises(ValueError, match=r"'x'.*missing \['reason'\]"):
        load_departures(bad)


def test_figure_titles_follow_the_paper():
    assert figure_title("results/figures/fig12_tracking.png").startswith("Fig. 12:")
    assert figure_title("fig16_square_wave.png") == \
        "Fig. 16: PD vs TD3 on the square wave trajectory (mean ± std, dots: seeds)"
    assert figure_title("bars_circle.png") == "bars circle"


def test_provenance_summary_lists_what_differs(tmp_path):
    a = provenance(tmp_path / "a.json", "aaa", 1.25)
    b = provenance(tmp_path / "b.json", "bbb", 2.0)
    summary = summarize_provenance([a, b])
    assert summary["jobs"] == 2
    assert summary["git_commit"] == "aaa, bbb"
    assert summary["wall_time_s"] == pytest.approx(3.25)
    assert summary["packages"] == {"numpy": "2.4.6"}
