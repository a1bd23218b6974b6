"""The comparison tables on small synthetic runs whose means, spreads, improvements and
intervals are known."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT

from vtd3.analysis.claims import load_claims
from vtd3.analysis.intervals import Bootstrap
from vtd3.analysis.metrics import CAR_METRICS, DIAGNOSTICS, METRICS
from vtd3.analysis.tables import (
    Run,
    TableFiles,
    improvement_range,
    markdown_table,
    quality_bar,
    read_metrics,
    summary_markdown,
    summary_table,
    write_tables,
)

PAPER = load_claims(ROOT / "paper" / "claims.yaml")
FOUR = ["triangular", "square", "sawtooth", "square_wave"]
BOOT = Bootstrap(resamples=2000, confidence=0.95, seed=0)


def runs_frame(values: dict[tuple[str, str], list[float]]) -> pd.DataFrame:
    """metrics.csv rows: every metric of (trajectory, controller) on seed i is values[...][i]."""
    rows = []
    for (trajectory, controller), per_seed in values.items():
        for seed, v in enumerate(per_seed):
            rows.append({"trajectory": trajectory, "controller": controller, "seed": seed,
                         **{m: v for m in METRICS}})
    return pd.DataFrame(rows)


def test_summary_means_spreads_improvement_and_paired_seeds():
    metrics = runs_frame({("triangular", "pd"): [10.0, 12.0, 14.0],
                          ("triangular", "td3"): [6.0, 13.0, 5.0]})
    summary = summary_table(metrics, PAPER, BOOT)
    assert len(summary) == len(METRICS)
    row = summary.set_index("metric").loc["Zdif"]
    assert row["n_seeds"] == 3
    assert row["pd_mean"] == pytest.approx(12.0)
    assert row["pd_std"] == pytest.approx(2.0)  # sample std of 10, 12, 14
    assert row["td3_mean"] == pytest.approx(8.0)
    assert row["improvement_pct_vs_pd"] == pytest.approx(100 * (12 - 8) / 12)
    # Seed 1 loses (13 > 12): the paired interval reaches below zero, and above the estimate.
    assert row["ci_low_vs_pd"] < 0 < 100 * (12 - 8) / 12 < row["ci_high_vs_pd"]
    assert row["ci_note_vs_pd"] == ""
    assert row["td3_better_seeds_vs_pd"] == 2
    assert row["paper_improvement_pct"] == pytest.approx(70.38)
    assert row["paper_source"] == "stated"
    ydif = summary.set_index("metric").loc["Ydif"]
    # The paper states Ydif on three trajectories; four times the 32.08 average pins the fourth.
    assert ydif["paper_improvement_pct"] == pytest.approx(4 * 32.08 - 18.85 - 45.36 - 35.52)
    assert ydif["paper_source"] == "derived"


def test_the_papers_td3_gets_its_own_improvement_columns_beside_td3s():
    metrics = runs_frame({("triangular", "pd"): [10.0, 12.0, 14.0],
                          ("triangular", "td3"): [6.0, 13.0, 5.0],
                          ("triangular", "td3_paper"): [20.0, 18.0, 13.0]})
    summary = summary_table(metrics, PAPER, BOOT)
    row = summary.set_index("metric").loc["Xdif"]
    assert row["improvement_pct_vs_pd"] == pytest.approx(100 * (12 - 8) / 12)  # td3's, as before
    assert row["td3_paper_improvement_pct_vs_pd"] == pytest.approx(100 * (12 - 17) / 12)
    assert row["td3_paper_ci_low_vs_pd"] <= row["td3_paper_improvement_pct_vs_pd"]
    assert row["td3_paper_better_seeds_vs_pd"] == 1  # only seed 2 (13 < 14)
    shown = summary_markdown(summary, ["pd", "td3", "td3_paper"])
    header = shown.splitlines()[0]
    assert "| TD3 vs PD |" in header and header.endswith("| TD3 (paper) vs PD | paper |")
    assert "-41.7 %" in shown and "(1/3)" in shown


def five_seeds(improvement_pct: float, noise: float, seed: int = 1) -> pd.DataFrame:
    """PD's metric on five seeds, and TD3's a known share below it with a little noise."""
    rng = np.random.default_rng(seed)
    pd_ = 10.0 + rng.normal(0.0, 1.0, 5)
    td3 = pd_ * (1 - improvement_pct / 100) + rng.normal(0.0, noise, 5)
    return runs_frame({("square", "pd"): list(pd_), ("square", "td3"): list(td3)})


def test_a_known_improvement_lies_in_its_interval_and_zero_does_not():
    row = summary_table(five_seeds(30.0, 0.2), PAPER, BOOT).iloc[0]
    assert row["ci_low_vs_pd"] < 30.0 < row["ci_high_vs_pd"]
    assert row["ci_low_vs_pd"] > 20.0 and row["ci_high_vs_pd"] < 40.0
    # Exactly 30 % on every seed: every resample gives 30 %, a point interval.
    exact = summary_table(five_seeds(30.0, 0.0), PAPER, BOOT).iloc[0]
    assert exact["ci_low_vs_pd"] == pytest.approx(30.0)
    assert exact["ci_high_vs_pd"] == pytest.approx(30.0)


def test_a_half_won_half_lost_set_gives_an_interval_around_zero():
    metrics = runs_frame({("square", "pd"): [10.0, 10.0, 10.0, 10.0, 10.0],
                          ("square", "td3"): [8.0, 12.0, 8.5, 11.5, 10.0]})
    row = summary_table(metrics, PAPER, BOOT).iloc[0]
    assert row["improvement_pct_vs_pd"] == pytest.approx(0.0)
    assert row["ci_low_vs_pd"] < -5 and row["ci_high_vs_pd"] > 5
    assert row["td3_better_seeds_vs_pd"] == 2


def test_one_seed_and_a_zero_pd_leave_the_interval_undefined():
    one = summary_table(runs_frame({("square", "pd"): [10.0], ("square", "td3"): [5.0]}),
                        PAPER, BOOT).iloc[0]
    assert one["improvement_pct_vs_pd"] == pytest.approx(50.0)
    assert math.isnan(one["ci_low_vs_pd"]) and math.isnan(one["ci_high_vs_pd"])
    assert one["ci_note_vs_pd"] == "one seed"
    zero = summary_table(runs_frame({("square", "pd"): [0.0, 0.0, 0.0],
                                     ("square", "td3"): [1.0, 2.0, 1.0]}), PAPER, BOOT).iloc[0]
    assert math.isnan(zero["improvement_pct_vs_pd"]) and math.isnan(zero["ci_low_vs_pd"])
    assert zero["ci_note_vs_pd"] == "PD's mean is 0"
    some = summary_table(runs_frame({("square", "pd"): [0.0, 2.0, 4.0],
                                     ("square", "td3"): [1.0, 1.0, 1.0]}), PAPER, BOOT).iloc[0]
    assert some["improvement_pct_vs_pd"] == pytest.approx(50.0)
    assert math.isnan(some["ci_low_vs_pd"])
    assert some["ci_note_vs_pd"] == "PD's metric is 0 on a seed"


def test_td3_is_compared_with_each_pd_separately():
    metrics = runs_frame({("square", "pd"): [10.0, 11.0, 12.0],
                          ("square", "pd_tuned"): [8.0, 8.5, 9.0],
                          ("square", "td3"): [8.0, 9.0, 9.0]})
    row = summary_table(metrics, PAPER, BOOT).iloc[0]
    assert row["improvement_pct_vs_pd"] == pytest.approx(100 * (11 - 26 / 3) / 11)
    assert row["improvement_pct_vs_pd_tuned"] == pytest.approx(100 * (8.5 - 26 / 3) / 8.5)
    assert row["td3_better_seeds_vs_pd"] == 3 and row["td3_better_seeds_vs_pd_tuned"] == 0


def test_pd_alone_gives_empty_comparison_columns():
    summary = summary_table(runs_frame({("square", "pd"): [1.0, 2.0]}), PAPER, BOOT)
    assert "td3_mean" not in summary
    assert summary["improvement_pct_vs_pd"].isna().all()
    assert summary["ci_low_vs_pd"].isna().all()
    assert summary["td3_better_seeds_vs_pd"].isna().all()
    assert summary["pd_mean"].tolist() == [1.5] * len(METRICS)


def test_controllers_with_different_seeds_are_refused():
    metrics = runs_frame({("square", "pd"): [1.0, 2.0], ("square", "td3"): [1.0]})
    with pytest.raises(ValueError, match="square.*seeds"):
        summary_table(metrics, PAPER, BOOT)


def test_range_over_the_four_trajectories():
    pd_td3 = {}
    for trajectory, td3 in zip(FOUR, [9.0, 5.0, 11.0, 8.0], strict=True):
        pd_td3[(trajectory, "pd")] = [10.0, 20.0]
        pd_td3[(trajectory, "td3")] = [td3, 2 * td3]
    ranges = improvement_range(runs_frame(pd_td3), PAPER, BOOT).set_index("metric")
    x = ranges.loc["Xdif"]
    assert x["baseline"] == "pd"
    assert x["min_pct"] == pytest.approx(-10.0) and x["min_trajectory"] == "sawtooth"
    assert x["max_pct"] == pytest.approx(50.0) and x["max_trajectory"] == "square"
    assert x["mean_pct"] == pytest.approx((10 + 50 - 10 + 20) / 4)
    # Every seed improves by the same share on each trajectory: a point interval.
    assert x["mean_ci_low"] == pytest.approx(17.5) and x["mean_ci_high"] == pytest.approx(17.5)
    assert x["paper_max_pct"] == pytest.approx(34.35)
    assert x["paper_max_trajectory"] == "square_wave"


def test_range_is_undefined_without_all_four_trajectories():
    metrics = runs_frame({("square", "pd"): [10.0], ("square", "td3"): [5.0]})
    ranges = improvement_range(metrics, PAPER, BOOT)
    assert ranges["max_pct"].isna().all()
    assert set(ranges["mean_ci_note"]) == {"not all four ran"}


def test_read_metrics_names_a_json_missing_a_metric(tmp_path):
    good, bad = tmp_path / "good.json", tmp_path / "bad.json"
    good.write_text(json.dumps({m: 1.0 for m in METRICS}))
    bad.write_text(json.dumps({"Xdif": 1.0}))
    table = read_metrics([(Run("square", "pd", 3), good)])
    assert table.columns.tolist() == ["trajectory", "controller", "seed", *METRICS,
                                      *CAR_METRICS, *DIAGNOSTICS]
    assert table.loc[0, "seed"] == 3
    with pytest.raises(ValueError, match="bad.json.*Ydif"):
        read_metrics([(Run("square", "pd", 0), bad)])


def test_markdown_table_escapes_pipes_and_formats_columns():
    md = markdown_table(pd.DataFrame({"a": ["x|y"], "b": [0.123456]}),
                        {"b": lambda v: f"{v:.2f}"})
    assert md.splitlines() == ["| a | b |", "|---|---|", "| x\\|y | 0.12 |"]


def metrics_jsons(tmp_path, values: dict[tuple[str, str], list[float]],
                  car: dict[str, float] | None = None) -> list:
    """A metrics json per run: every metric of (trajectory, controller) on seed i, and the
    car's metrics `car` where given."""
    runs = []
    for (trajectory, controller), per_seed in values.items():
        for seed, value in enumerate(per_seed):
            path = tmp_path / f"{trajectory}_{controller}_{seed}.json"
            path.write_text(json.dumps({**{m: value for m in METRICS}, **(car or {})}))
            runs.append((Run(trajectory, controller, seed), path))
    return runs


def table_files(folder, heldout: bool = False) -> TableFiles:
    folder.mkdir(exist_ok=True)
    return TableFiles(*(folder / n for n in ("m.csv", "s.csv", "s.md", "r.csv")),
                      generalisation_csv=folder / "g.csv" if heldout else None)


def test_write_tables_writes_every_file(tmp_path):
    runs = metrics_jsons(tmp_path, {("sawtooth", "pd"): [2.0], ("sawtooth", "td3"): [1.0]})
    files = table_files(tmp_path / "out")
    write_tables(runs, PAPER, files, BOOT)
    assert len(pd.read_csv(files.metrics_csv)) == 2
    summary = pd.read_csv(files.summary_csv)
    assert summary["improvement_pct_vs_pd"].tolist() == [50.0] * len(METRICS)
    md = files.summary_md.read_text()
    assert ("| sawtooth | JrmsX (m/s^3) | 1 | 2 | 1 | +50.0 % (no interval: one seed) (1/1) "
            "| +60.64 % |") in md
    assert "Generalisation" not in md
    assert len(pd.read_csv(files.range_csv)) == len(METRICS)
    assert not list(files.summary_csv.parent.glob(".*tmp*"))  # atomic writes leave no temps


def test_the_car_stands_beside_its_smoothness_metrics_and_older_runs_still_read(tmp_path):
    values = {("square", "pd"): [2.0, 3.0], ("square", "td3"): [1.0, 1.5]}
    car = {"car_JvX": 0.05, "car_JvY": 0.04, "car_JrmsX": 0.8, "car_JrmsY": 0.7}
    files = table_files(tmp_path / "new")
    write_tables(metrics_jsons(tmp_path, values, car), PAPER, files, BOOT)
    assert pd.read_csv(files.metrics_csv)["car_JvX"].tolist() == [0.05] * 4
    summary = pd.read_csv(files.summary_csv).set_index("metric")
    assert summary.loc["JvX", "car"] == pytest.approx(0.05)
    assert summary.loc["JrmsY", "car"] == pytest.approx(0.7)
    assert summary.loc[["Xdif", "Ydif", "Zdif"], "car"].isna().all()
    md = files.summary_md.read_text()
    assert "| PD | TD3 | car (perfect follower) | TD3 vs PD |" in md
    assert "| square | JvX (m/s) | 2 | 2.5 ± 0.707 | 1.25 ± 0.354 | 0.05 | +50.0 %" in md
    assert "| square | Xdif (m) | 2 | 2.5 ± 0.707 | 1.25 ± 0.354 | - | +50.0 %" in md
    # A json of an older run, without the car's metrics: read, the car NaN and not shown.
    old = table_files(tmp_path / "old")
    write_tables(metrics_jsons(tmp_path, values), PAPER, old, BOOT)
    assert pd.read_csv(old.metrics_csv)[list(CAR_METRICS)].isna().all().all()
    assert pd.read_csv(old.summary_csv)["car"].isna().all()
    assert "perfect follower" not in old.summary_md.read_text()


def test_the_same_runs_give_byte_identical_tables(tmp_path):
    rng = np.random.default_rng(3)
    values = {}
    for t in FOUR:
        base = list(10 + rng.normal(0, 1, 5))
        values[(t, "pd")] = base
        values[(t, "td3")] = [0.8 * b + rng.normal(0, 0.3) for b in base]
    runs = metrics_jsons(tmp_path, values)
    first, again = table_files(tmp_path / "a"), table_files(tmp_path / "b")
    write_tables(runs, PAPER, first, BOOT)
    write_tables(runs, PAPER, again, BOOT)
    for name in ("metrics_csv", "summary_csv", "summary_md", "range_csv"):
        a, b = getattr(first, name), getattr(again, name)
        assert a.read_bytes() == b.read_bytes(), name
    # The bootstrap seed is what fixes them: another draws other resamples.
    other = table_files(tmp_path / "c")
    write_tables(runs, PAPER, other, Bootstrap(2000, 0.95, seed=1))
    assert other.summary_csv.read_bytes() != first.summary_csv.read_bytes()


def test_held_out_trajectories_get_their_own_table(tmp_path):
    runs = metrics_jsons(tmp_path, {("square", "pd"): [2.0, 2.2, 2.4],
                                    ("square", "td3"): [1.0, 1.2, 1.1],
                                    ("loop", "pd"): [4.0, 4.4, 4.2],
                                    ("loop", "td3"): [3.0, 3.1, 3.3]})
    files = table_files(tmp_path / "out", heldout=True)
    summary = write_tables(runs, PAPER, files, BOOT, heldout=["loop"])
    general = pd.read_csv(files.generalisation_csv)
    assert list(general.columns) == list(summary.columns)
    assert set(general["trajectory"]) == {"loop"} and set(summary["trajectory"]) == {"square"}
    assert general["improvement_pct_vs_pd"].iloc[0] == pytest.approx(100 * (4.2 - 9.4 / 3) / 4.2)
    assert general["paper_improvement_pct"].isna().all()
    md = files.summary_md.read_text()
    section = md.split("## Generalisation: held-out trajectories", 1)[1].split("\n## ", 1)[0]
    assert "| loop | Xdif (m) | 3 |" in section and "square" not in section
    assert len(pd.read_csv(files.metrics_csv)) == 12  # every run, held out or not
    # Held-out runs need the table, and the table held-out runs.
    with pytest.raises(ValueError, match="go together"):
        write_tables(runs, PAPER, table_files(tmp_path / "x"), BOOT, heldout=["loop"])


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
