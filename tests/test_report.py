"""The reproduction report, rendered from small synthetic tables with the real template."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import pandas as pd
import pytest
from conftest import ROOT, config_with

from vtd3.claims import claims_table, evaluate_claims, load_claims
from vtd3.metrics import METRICS
from vtd3.report import (
    Departure,
    ReportInputs,
    applies,
    comparison,
    figure_title,
    load_departures,
    publish,
    summarize_provenance,
    write_report,
)
from vtd3.tables import Run, TableFiles, improvements, write_tables

PAPER = load_claims(ROOT / "paper" / "claims.yaml")
FOUR = ["triangular", "square", "sawtooth", "square_wave"]


def provenance(path: Path, commit: str, wall: float) -> Path:
    path.write_text(json.dumps({"git_commit": commit, "config_hash": "abc", "seed": 0,
                                "python": "3.11.7", "platform": "Linux",
                                "packages": {"numpy": "2.4.6"}, "wall_time_s": wall}))
    return path


def build_inputs(tmp_path: Path, controllers: dict[str, float]) -> ReportInputs:
    """Tables of one seed on the paper's four trajectories: every metric of a controller is the
    given value, except TD3's Zdif on the square, which is worse than PD's."""
    runs = []
    for trajectory in FOUR:
        for controller, value in controllers.items():
            values = {m: value for m in METRICS}
            if controller == "td3" and trajectory == "square":
                values["Zdif"] = 3.0
            path = tmp_path / f"{trajectory}_{controller}.json"
            path.write_text(json.dumps(values))
            runs.append((Run(trajectory, controller, 0), path))
    files = TableFiles(*(tmp_path / n for n in ("metrics.csv", "summary.csv", "summary.md",
                                                "range.csv")))
    summary = write_tables(runs, PAPER, files)
    claims_csv = tmp_path / "claims.csv"
    claims_table(evaluate_claims(PAPER, improvements(summary), 5.0)).to_csv(claims_csv,
                                                                             index=False)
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
    inputs = build_inputs(tmp_path, {"pd": 2.0, "td3": 1.5})
    out = tmp_path / "report" / "reproduction.md"
    write_report(report_cfg, inputs, out)
    text = out.read_text()
    assert "{{" not in text and "{%" not in text
    # 27 of 28 pairs improve by 25 %; TD3's worse Zdif on the square is named with its numbers.
    assert "TD3 has a lower mean than PD in 27 of the 28" in text
    assert "| square | Zdif (m) | 2 | 3 | -50.0 % |" in text
    assert "Zdif +6.2 %" in text  # its mean improvement: (25 + 25 + 25 - 50) / 4
    # The summary table is the generated one, verbatim.
    body = inputs.summary_md.read_text().split("\n", 1)[1].strip().splitlines()
    assert all(line in text for line in body if line.startswith("|"))
    # Verdicts, counted from claims.csv: 25 % everywhere passes no min/max/mean of the paper's.
    claims = pd.read_csv(inputs.claims_csv).drop_duplicates("claim")
    counts = claims["verdict"].value_counts()
    assert f"Verdicts: {counts.get('holds', 0)} hold, {counts.get('partly', 0)} hold partly" \
        in text
    assert "### abstract-outperforms (Abstract): partly" in text
    assert "better on 27 of 28; not better: Zdif square (-50.0 %)" in text
    # Departures that apply to this config, figure links relative to the report, provenance.
    for departure in load_departures(inputs.departures):
        assert (f"**{departure.topic}.**" in text) == applies(departure, report_cfg.raw)
    assert "![Fig. 14: PD vs TD3 on the square trajectory" in text
    assert "(../figures/fig14_square.png)" in text
    assert "Jobs with a provenance record: 2, 6 s of job time" in text
    assert "Git commit: `c0ffee`" in text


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


def test_report_without_td3_says_so(tmp_path):
    cfg = config_with(controllers=["pd"], seeds=[0])
    inputs = build_inputs(tmp_path, {"pd": 2.0})
    out = tmp_path / "reproduction.md"
    write_report(cfg, inputs, out)
    text = out.read_text()
    assert "**TD3 was not evaluated in this run**" in text
    assert f"0 do not hold, {len(PAPER.claims)} not evaluated" in text


def test_comparison_lists_exactly_the_pairs_td3_does_not_win():
    summary = pd.DataFrame({
        "trajectory": ["a", "a", "b"], "metric": ["Xdif", "Ydif", "Xdif"], "unit": ["m"] * 3,
        "pd_mean": [1.0, 1.0, 2.0], "td3_mean": [0.5, 1.0, 3.0],
        "improvement_pct": [50.0, 0.0, -50.0]})
    result = comparison(summary)
    assert (result["better"], result["pairs"]) == (1, 3)
    rows = [ln for ln in result["worse_table"].splitlines()[2:]]
    assert rows == ["| a | Ydif (m) | 1 | 1 | +0.0 % |", "| b | Xdif (m) | 2 | 3 | -50.0 % |"]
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


def test_publish_copies_into_the_same_layout(tmp_path):
    src = tmp_path / "results" / "figures" / "f.png"
    src.parent.mkdir(parents=True)
    src.write_bytes(b"png")
    dst = tmp_path / "paper" / "results" / "figures" / "f.png"
    publish([(src, dst)])
    assert dst.read_bytes() == b"png"
    assert not [p for p in dst.parent.iterdir() if re.search(r"tmp", p.name)]
