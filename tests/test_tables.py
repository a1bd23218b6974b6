"""The comparison tables on small synthetic runs whose means, spreads and improvements are known."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest
from conftest import ROOT

from vtd3.claims import load_claims
from vtd3.metrics import DIAGNOSTICS, METRICS
from vtd3.tables import (
    Run,
    TableFiles,
    improvement,
    improvement_range,
    improvements,
    markdown_table,
    quality_bar,
    read_metrics,
    summary_table,
    write_tables,
)

PAPER = load_claims(ROOT / "paper" / "claims.yaml")
FOUR = ["triangular", "square", "sawtooth", "square_wave"]


def runs_frame(values: dict[tuple[str, str], list[float]]) -> pd.DataFrame:
    """metrics.csv rows: every metric of (trajectory, controller) on seed i is values[...][i]."""
    rows = []
    for (trajectory, controller), per_seed in values.items():
        for seed, v in enumerate(per_seed):
            rows.append({"trajectory": trajectory, "controller": controller, "seed": seed,
                         **{m: v for m in METRICS}})
    return pd.DataFrame(rows)


def test_improvement_is_the_relative_reduction_from_pd():
    assert improvement(10.0, 7.0) == pytest.approx(30.0)
    assert improvement(4.0, 5.0) == pytest.approx(-25.0)
    assert math.isnan(improvement(0.0, 1.0))
    assert math.isnan(improvement(math.nan, 1.0))


def test_summary_means_spreads_improvement_and_paired_seeds():
    metrics = runs_frame({("triangular", "pd"): [10.0, 12.0, 14.0],
                          ("triangular", "td3"): [6.0, 13.0, 5.0]})
    summary = summary_table(metrics, PAPER)
    assert len(summary) == len(METRICS)
    row = summary.set_index("metric").loc["Zdif"]
    assert row["n_seeds"] == 3
    assert row["pd_mean"] == pytest.approx(12.0)
    assert row["pd_std"] == pytest.approx(2.0)  # sample std of 10, 12, 14
    assert row["td3_mean"] == pytest.approx(8.0)
    assert row["improvement_pct"] == pytest.approx(100 * (12 - 8) / 12)
    assert row["td3_better_seeds"] == 2  # seed 1: 13 > 12
    assert row["paper_improvement_pct"] == pytest.approx(70.38)
    assert row["paper_source"] == "stated"
    ydif = summary.set_index("metric").loc["Ydif"]
    # The paper states Ydif on three trajectories; four times the 32.08 average pins the fourth.
    assert ydif["paper_improvement_pct"] == pytest.approx(4 * 32.08 - 18.85 - 45.36 - 35.52)
    assert ydif["paper_source"] == "derived"


def test_pd_alone_gives_empty_comparison_columns():
    summary = summary_table(runs_frame({("square", "pd"): [1.0, 2.0]}), PAPER)
    assert "td3_mean" not in summary
    assert summary["improvement_pct"].isna().all()
    assert summary["td3_better_seeds"].isna().all()
    assert summary["pd_mean"].tolist() == [1.5] * len(METRICS)


def test_controllers_with_different_seeds_are_refused():
    metrics = runs_frame({("square", "pd"): [1.0, 2.0], ("square", "td3"): [1.0]})
    with pytest.raises(ValueError, match="square.*different seeds"):
        summary_table(metrics, PAPER)


def test_range_over_the_four_trajectories():
    pd_td3 = {}
    for trajectory, td3 in zip(FOUR, [9.0, 5.0, 11.0, 8.0], strict=True):
        pd_td3[(trajectory, "pd")] = [10.0]
        pd_td3[(trajectory, "td3")] = [td3]
    ranges = improvement_range(summary_table(runs_frame(pd_td3), PAPER), PAPER).set_index(
        "metric")
    x = ranges.loc["Xdif"]
    assert x["min_pct"] == pytest.approx(-10.0) and x["min_trajectory"] == "sawtooth"
    assert x["max_pct"] == pytest.approx(50.0) and x["max_trajectory"] == "square"
    assert x["mean_pct"] == pytest.approx((10 + 50 - 10 + 20) / 4)
    assert x["paper_max_pct"] == pytest.approx(34.35)
    assert x["paper_max_trajectory"] == "square_wave"


def test_range_is_undefined_without_all_four_trajectories():
    metrics = runs_frame({("square", "pd"): [10.0], ("square", "td3"): [5.0]})
    summary = summary_table(metrics, PAPER)
    assert improvements(summary)[("Xdif", "square")] == pytest.approx(50.0)
    assert improvement_range(summary, PAPER)["max_pct"].isna().all()


def test_read_metrics_names_a_json_missing_a_metric(tmp_path):
    good, bad = tmp_path / "good.json", tmp_path / "bad.json"
    good.write_text(json.dumps({m: 1.0 for m in METRICS}))
    bad.write_text(json.dumps({"Xdif": 1.0}))
    table = read_metrics([(Run("square", "pd", 3), good)])
    assert table.columns.tolist() == ["trajectory", "controller", "seed", *METRICS,
                                      *DIAGNOSTICS]
    assert table.loc[0, "seed"] == 3
    with pytest.raises(ValueError, match="bad.json.*Ydif"):
        read_metrics([(Run("square", "pd", 0), bad)])


def test_markdown_table_escapes_pipes_and_formats_columns():
    md = markdown_table(pd.DataFrame({"a": ["x|y"], "b": [0.123456]}),
                        {"b": lambda v: f"{v:.2f}"})
    assert md.splitlines() == ["| a | b |", "|---|---|", "| x\\|y | 0.12 |"]


def test_write_tables_writes_every_file(tmp_path):
    runs = []
    for c, value in (("pd", 2.0), ("td3", 1.0)):
        path = tmp_path / f"{c}.json"
        path.write_text(json.dumps({m: value for m in METRICS}))
        runs.append((Run("sawtooth", c, 0), path))
    files = TableFiles(*(tmp_path / n for n in ("m.csv", "s.csv", "s.md", "r.csv")))
    write_tables(runs, PAPER, files)
    assert len(pd.read_csv(files.metrics_csv)) == 2
    summary = pd.read_csv(files.summary_csv)
    assert summary["improvement_pct"].tolist() == [50.0] * len(METRICS)
    md = files.summary_md.read_text()
    assert "| sawtooth | JrmsX (m/s^3) | 1 | 2 | 1 | +50.0 % | 1/1 | +60.64 % |" in md
    assert len(pd.read_csv(files.range_csv)) == len(METRICS)
    assert not list(tmp_path.glob(".*tmp*"))  # atomic writes leave no temporary files


def test_quality_bar_compares_td3_means_with_pd_within_the_issue_margins():
    rows = []
    for seed in (0, 1):
        base = {"trajectory": "square", "seed": seed, **dict.fromkeys(METRICS, 1.0)}
        rows.append({**base, "controller": "pd", "seen_visible": 1.0})
        # TD3: Xdif just below PD, Ydif 9 % above, JvX 30 % above, JvY 25 % above; it misses
        # 1.5 % of the visible frames (mean over the two seeds).
        rows.append({**base, "controller": "td3", "Xdif": 0.99, "Ydif": 1.09, "JvX": 1.3,
                     "JvY": 1.25, "seen_visible": 0.97 if seed else 1.0})
    bar = quality_bar(pd.DataFrame(rows)).set_index("check")
    assert bar["met"].to_dict() == {"Xdif": True, "Ydif": True, "JvX": False, "JvY": True,
                                    "seen_visible": False}
    assert bar.loc["Ydif", "limit"] == pytest.approx(1.1)
    assert bar.loc["seen_visible", "td3"] == pytest.approx(0.985)
