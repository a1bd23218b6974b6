"""The variant tables of docs/td3.md: built from the seeds research/td3_variant.py keeps in the
repository, never typed in, and refused when a kept seed ran another recipe; the tables against
PD's front of the variants run through the workflow, printed by research/matched_table.py from
the tables research/variants/workflow keeps; and research/compare_runs.py, which compares two
runs' metrics as the rollout test bounds them."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from research import matched_table
from research.compare_runs import METRICS, compare
from research.kept import read_variants
from research.td3_variant import learning_curve, run_seed
from research.variant_table import HEADER, table

ROOT = Path(__file__).resolve().parents[1]

TRAJECTORIES = ["triangular", "square", "sawtooth", "square_wave"]
KEPT = ROOT / "research/variants"
VARIANT_DOC = ROOT / "docs/td3.md"


def write_seed(folder: Path, seed: int, xdif: float, record: dict) -> None:
    rows = [{"trajectory": t, "seed": seed, "Xdif": xdif * (i + 1), "Ydif": 2.0, "JvX": 0.1,
             "JvY": 0.2, "chatter_x": 0.5, "chatter_y": 1.0, "flips_x": 0.4, "flips_y": 0.5,
             "seen_visible": 1.0} for i, t in enumerate(TRAJECTORIES)]
    (folder / f"seed{seed}").mkdir(parents=True)
    pd.DataFrame(rows).to_csv(folder / f"seed{seed}" / "metrics.csv", index=False)
    (folder / f"seed{seed}" / "seed.json").write_text(json.dumps({"seed": seed, **record}))


def test_learning_curve_means_each_block_and_counts_losses():
    steps = np.arange(2500)
    detected = steps % 10 != 0  # one loss in ten steps
    log = pd.DataFrame({"step": steps, "stage": np.where(steps < 1000, 1, 2), "episode": 0,
                        "reward": steps.astype(float), "Rs": 0.0, "Rspeed": 0.0,
                        "Rstability": 0.0, "Rerror": -1.0, "Rchange": 0.0,
                        "s1": np.where(detected, -0.5, np.nan), "s2": 0.25, "detected": detected})
    curve = learning_curve(log, block=1000)
    assert curve["step_end"].tolist() == [1000, 2000, 2500]
    assert curve["stage"].tolist() == [1, 2, 2]
    assert curve["reward"].tolist() == [499.5, 1499.5, 2249.5]
    assert curve["abs_s1"].tolist() == [0.5, 0.5, 0.5]  # the lost steps' NaN left out
    assert curve["lost"].tolist() == [100, 100, 50]


def test_a_seed_kept_with_the_same_set_is_not_run_again(tmp_path):
    """On a new machine (no results/) a kept seed of the same set and perception is done."""
    write_seed(tmp_path / "kept", 0, 1.0, {"perception": "yolo", "set": {"a": 1},
                                           "detector": "d1"})
    record = run_seed({"a": 1}, "yolo", {}, 0, tmp_path / "out", tmp_path / "kept" / "seed0",
                      "d1")
    assert record["set"] == {"a": 1} and not (tmp_path / "out").exists()


def test_table_means_the_seeds_and_counts_the_bar(tmp_path):
    for seed, xdif in ((0, 1.0), (1, 3.0)):
        write_seed(tmp_path / "pd_yolo", seed, 4.0, {"perception": "yolo"})
        write_seed(tmp_path / "V", seed, xdif, {"perception": "yolo", "set": {"a": 1}})
    lines = table(["V"], tmp_path, {"V": {"a": 1}})
    assert lines[0] == HEADER
    pd_row, v_row = lines[2:]
    assert pd_row.startswith("| PD (kp 20, kd 2) | 0-1 | 4.00 / 8.00 / 12.00 / 16.00 |")
    # TD3's mean Xdif 2, 4, 6, 8 is under PD's everywhere; the rest equals PD's, within the bar.
    assert v_row.startswith("| TD3, `V` | 0-1 | 2.00 / 4.00 / 6.00 / 8.00 | 2.00 / 2.00")
    assert v_row.endswith("| 16 of 16 |")
    assert table(["V"], tmp_path, {}, seeds=[1])[3].startswith("| TD3, `V` | 1 | 3.00 / 6.00")


def test_table_refuses_a_seed_of_another_recipe_or_perception(tmp_path):
    write_seed(tmp_path / "pd_yolo", 0, 4.0, {"perception": "yolo"})
    write_seed(tmp_path / "V", 0, 1.0, {"perception": "yolo", "set": {"a": 1}})
    with pytest.raises(SystemExit, match=r"V/seed0 was run with another set"):
        table(["V"], tmp_path, {"V": {"a": 2}})
    write_seed(tmp_path / "W", 0, 1.0, {"perception": "oracle", "set": {}})
    with pytest.raises(SystemExit, match="different perceptions"):
        table(["V", "W"], tmp_path, {})
    write_seed(tmp_path / "X", 0, 1.0, {"perception": "yolo", "set": {}, "detector": "other"})
    with pytest.raises(SystemExit, match="different detectors"):
        table(["V", "X"], tmp_path, {})
    with pytest.raises(SystemExit, match=r"seeds \[3\] are not kept"):
        table(["V"], tmp_path, {}, seeds=[0, 3])


def doc_rows() -> list[tuple[str, list[int], str]]:
    """(variant, seeds, line) of every TD3 row in docs/td3.md's tables with the variant header."""
    rows, in_table = [], False
    for line in VARIANT_DOC.read_text().splitlines():
        in_table = line == HEADER or (in_table and line.startswith("|"))
        match = re.match(r"\| TD3, `([^`]+)` \| ([0-9, -]+) \|", line) if in_table else None
        if match:
            label = match.group(2)
            if "-" in label:
                first, last = map(int, label.split("-"))
                seeds = list(range(first, last + 1))
            else:
                seeds = [int(s) for s in label.split(",")]
            rows.append((match.group(1), seeds, line))
    return rows


def test_doc_variant_rows_are_the_kept_seeds_means():
    """Each TD3 row of docs/td3.md, and the PD row above it, is what variant_table.py prints
    from research/variants for that variant's seeds now, to every digit."""
    rows = doc_rows()
    assert rows, "docs/td3.md has no variant table"
    sets = {v["name"]: v["set"] for v in read_variants(ROOT / "research/td3_variants.yaml")}
    doc = VARIANT_DOC.read_text()
    for name, seeds, line in rows:
        pd_row, td3_row = table([name], KEPT, sets, seeds)[2:]
        assert line == td3_row, name
        assert pd_row in doc, f"PD's row on seeds {seeds}"


def write_matched(folder: Path, rows: list[dict]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(folder / "matched.csv", index=False)


def matched_row(controller: str, trajectory: str, axis: str, **values: float) -> dict:
    base = {"accuracy_pct": -10.0, "accuracy_low": -20.0, "accuracy_high": 5.0,
            "error_mean": 1.0, "jitter_mean": 0.1}
    return {"controller": controller, "trajectory": trajectory, "axis": axis,
            **base, **values}


def test_matched_table_formats_the_cells_and_takes_the_controller_asked(tmp_path):
    rows = [matched_row(c, t, a) for c in ("td3", "td3_paper")
            for t in matched_table.TRAJECTORIES for a in "xy"]
    rows[0].update(accuracy_pct=-44.52, accuracy_low=-88.3967, accuracy_high=-4.9896,
                   error_mean=0.9985, jitter_mean=0.10680)
    rows[1].update(accuracy_pct=math.nan, accuracy_low=math.nan, accuracy_high=math.nan,
                   error_mean=3.254, jitter_mean=0.1265)
    rows[8].update(accuracy_pct=4.56, accuracy_low=0.04, accuracy_high=6.35)
    write_matched(tmp_path / "V", rows)
    out = matched_table.tables([matched_table.parse_row("V"),
                                matched_table.parse_row("V:td3_paper=E")], tmp_path)
    x, y = out["x"], out["y"]
    assert x[:2] == y[:2] == [matched_table.HEADER, matched_table.SEPARATOR]
    assert x[2].startswith("| V | -44.5 [-88.4, -5.0]<br>1.00 m, 0.107 m/s | -10.0 [-20.0, +5.0]")
    assert y[2].startswith("| V | undefined<br>3.25 m, 0.127 m/s | ")
    assert x[3] == "| E | " + " | ".join(["+4.6 [+0.0, +6.3]<br>1.00 m, 0.100 m/s"]
                                         + ["-10.0 [-20.0, +5.0]<br>1.00 m, 0.100 m/s"] * 3) + " |"


def test_matched_table_refuses_a_missing_controller_or_a_doubled_row(tmp_path):
    rows = [matched_row("td3", t, a) for t in matched_table.TRAJECTORIES for a in "xy"]
    write_matched(tmp_path / "V", rows)
    with pytest.raises(SystemExit, match="no rows of controller 'pi'"):
        matched_table.tables([matched_table.parse_row("V:pi")], tmp_path)
    write_matched(tmp_path / "W", rows + [rows[3]])
    with pytest.raises(SystemExit, match=r"more than one row .*\('square', 'y'\)"):
        matched_table.tables([matched_table.parse_row("W")], tmp_path)
    write_matched(tmp_path / "X", rows[1:])
    with pytest.raises(SystemExit, match=r"no row for \[\('triangular', 'x'\)\]"):
        matched_table.tables([matched_table.parse_row("X")], tmp_path)
    with pytest.raises(SystemExit, match="NAME"):
        matched_table.parse_row("V:")


def test_pairs_vs_pd_counts_the_intervals_clear_of_zero(tmp_path):
    summary = pd.DataFrame([
        {"trajectory": "square", "metric": "Xdif", "ci_low_vs_pd": 1.0, "ci_high_vs_pd": 9.0,
         "td3_paper_ci_low_vs_pd": -9.0, "td3_paper_ci_high_vs_pd": -1.0},
        {"trajectory": "square", "metric": "JvX", "ci_low_vs_pd": -1.0, "ci_high_vs_pd": 1.0,
         "td3_paper_ci_low_vs_pd": -9.0, "td3_paper_ci_high_vs_pd": -0.5},
        {"trajectory": "circle", "metric": "Xdif", "ci_low_vs_pd": 1.0, "ci_high_vs_pd": 2.0,
         "td3_paper_ci_low_vs_pd": 1.0, "td3_paper_ci_high_vs_pd": 2.0}])
    (tmp_path / "V").mkdir()
    summary.to_csv(tmp_path / "V" / "summary.csv", index=False)
    count = matched_table.pairs_vs_pd
    assert count(tmp_path, matched_table.Row("V")) == {"pairs": 2, "better": 1, "worse": 0}
    assert count(tmp_path, matched_table.Row("V", "td3_paper")) == {"pairs": 2, "better": 0,
                                                                     "worse": 2}


MARKER = re.compile(r"<!-- matched_table: (.+?) -->")


def doc_matched_tables() -> list[tuple[list[str], dict[str, list[str]]]]:
    """(rows named, {axis: table lines}) of each `matched_table` marker in docs/td3.md: the
    table under each axis's heading that follows the marker, before the next heading."""
    lines = VARIANT_DOC.read_text().splitlines()
    found = []
    for i, line in enumerate(lines):
        match = MARKER.fullmatch(line.strip())
        if not match:
            continue
        end = next((j for j in range(i + 1, len(lines)) if lines[j].startswith("#")),
                   len(lines))
        section, tables = lines[i + 1:end], {}
        for axis, heading in matched_table.AXES.items():
            assert heading in section, f"no {heading} after {line}"
            start = section.index(heading)
            first = section.index(matched_table.HEADER, start)
            assert all(not s.strip() for s in section[start + 1:first]), heading
            last = next((k for k in range(first, len(section))
                         if not section[k].startswith("|")), len(section))
            tables[axis] = section[first:last]
        found.append((match.group(1).split(), tables))
    return found


def test_doc_matched_tables_are_the_kept_workflow_runs():
    """Each table of docs/td3.md under a `matched_table` marker is, line for line, what
    research/matched_table.py prints from research/variants/workflow for the rows the marker
    names, and the counts of pairs quoted after it are summary.csv's."""
    found = doc_matched_tables()
    assert found, "docs/td3.md has no matched_table marker"
    for names, doc in found:
        rows = [matched_table.parse_row(n) for n in names]
        assert doc == matched_table.tables(rows), names
    text = " ".join(VARIANT_DOC.read_text().split())
    kept = matched_table.KEPT
    n = {r: matched_table.pairs_vs_pd(kept, matched_table.Row(r))
         for r in ("Q", "V_vel", "V_priv", "V_asym", "V_int", "V_T")}
    assert {c["pairs"] for c in n.values()} == {28}
    assert f"(`summary.csv`, {n['Q']['pairs']} pairs)" in text
    assert (f"better on {n['V_vel']['better']} (V_vel), {n['V_priv']['better']}, "
            f"{n['V_asym']['better']}, {n['V_int']['better']} and {n['V_T']['better']} (V_T) "
            f"pairs, against Q's {n['Q']['better']}. V_T's {n['V_T']['better']} are") in text


def test_compare_runs_flags_what_the_rollout_test_would_fail():
    """research/compare_runs.py: seed means over the seeds both runs flew, and a change
    flagged only past both of tests/test_rollout.py's bounds (25 % and 0.003)."""
    def run(xdif: list[float], zdif: float, seeds=(0, 1)) -> pd.DataFrame:
        rows = [{"trajectory": "square", "controller": "pd", "seed": s,
                 **dict.fromkeys(METRICS, 1.0), "Xdif": x, "Zdif": zdif}
                for s, x in zip(seeds, xdif, strict=True)]
        other = {**rows[0], "controller": "td3", "Xdif": 99.0}
        return pd.DataFrame([*rows, other])

    before, after = run([2.0, 4.0], 0.010), run([4.0, 4.0, 9.0], 0.012, seeds=(0, 1, 2))
    table = compare(before, after)
    assert table.attrs["seeds"] == [0, 1]  # seed 2 flew in one run only
    xdif, zdif = table.loc[("square", "Xdif")], table.loc[("square", "Zdif")]
    assert (xdif["before"], xdif["after"]) == (3.0, 4.0)
    assert xdif["change_pct"] == pytest.approx(100 / 3) and xdif["moved"]
    assert zdif["change_pct"] == pytest.approx(20.0) and not zdif["moved"]
    assert not compare(before, run([2.0, 4.0], 0.016))["moved"].loc[("square", "Xdif")]
    # A small metric: +60 % (0.006) is past both bounds, +25 % (0.0025) not past the floor.
    assert compare(before, run([2.0, 4.0], 0.016))["moved"].loc[("square", "Zdif")]
    assert not compare(before, run([2.0, 4.0], 0.0125))["moved"].loc[("square", "Zdif")]
    with pytest.raises(ValueError, match="'oracle'"):
        compare(before, after, controller="oracle")
