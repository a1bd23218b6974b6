"""The perception ablation: its table from small synthetic metrics files (known means, known
changes and intervals), its config, and its targets in the smoke DAG, outside rule all."""

from __future__ import annotations

import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT, SNAKEMAKE, config_with, copy_repo
from test_cluster import Job, parse_dry_run

from vtd3.analysis.ablation import ablation_table, read_ablation_metrics, write_ablation
from vtd3.analysis.intervals import Bootstrap, Paired, pair_interval
from vtd3.analysis.metrics import METRICS
from vtd3.analysis.tables import Run
from vtd3.config import load_config, read_yaml

BOOT = Bootstrap(resamples=2000, confidence=0.95, seed=0)
SEEDS = [0, 1, 2, 3]
# Each metric's value per seed under the study's perception (yolo): mean 2.5.
REFERENCE = np.array([1.0, 2.0, 3.0, 4.0])
# Under yolo_raw every value doubles (+100 % on every seed, a point interval); under the oracle
# each falls by 0.5 (mean 2.0, -20 %, an interval around it since the seeds' ratios differ).
UNDER = {"oracle": REFERENCE - 0.5, "yolo": REFERENCE, "yolo_raw": 2 * REFERENCE}


def metrics_files(tmp_path: Path, under=UNDER, seeds=SEEDS,
                  controllers=("pd", "td3")) -> list[tuple[str, Run, Path]]:
    """A metrics json per (perception, controller, seed) on the triangle; TD3's values are
    PD's plus 1, so its means are 1 higher."""
    runs = []
    for perception, values in under.items():
        for k, controller in enumerate(controllers):
            for seed, value in zip(seeds, values, strict=True):
                path = tmp_path / f"{perception}_{controller}_{seed}.json"
                path.write_text(json.dumps({m: float(value) + k for m in METRICS}))
                runs.append((perception, Run("triangular", controller, seed), path))
    return runs


def test_known_means_give_known_changes_and_intervals(tmp_path):
    csv, md = tmp_path / "ablation.csv", tmp_path / "ablation.md"
    table = write_ablation(metrics_files(tmp_path), "yolo", BOOT, csv, md)
    assert len(table) == 2 * len(METRICS)  # pd and td3, every metric, on the one trajectory
    # The reference's column first, then the others in the order of the runs.
    assert list(table.columns[:8]) == ["trajectory", "controller", "metric", "unit", "n_seeds",
                                       "yolo_mean", "oracle_mean", "yolo_raw_mean"]
    pd_x = table[(table["controller"] == "pd") & (table["metric"] == "Xdif")].iloc[0]
    assert (pd_x["n_seeds"], pd_x["yolo_mean"], pd_x["oracle_mean"], pd_x["yolo_raw_mean"]) \
        == (4, 2.5, 2.0, 5.0)
    # yolo_raw doubles every seed's value: +100 %, every resample the same.
    assert (pd_x["change_pct_yolo_raw"], pd_x["ci_low_yolo_raw"],
            pd_x["ci_high_yolo_raw"]) == pytest.approx((100.0, 100.0, 100.0))
    # The oracle: 100 (2.0 - 2.5) / 2.5 = -20 %, its interval the improvement's of
    # vtd3.analysis.intervals for (yolo, oracle), negated and swapped.
    improvement = pair_interval(Paired(REFERENCE, REFERENCE - 0.5), BOOT)
    assert pd_x["change_pct_oracle"] == pytest.approx(-20.0)
    assert (pd_x["ci_low_oracle"], pd_x["ci_high_oracle"]) == \
        pytest.approx((-improvement.high, -improvement.low))
    assert pd_x["ci_low_oracle"] < -20.0 < pd_x["ci_high_oracle"] < 0
    # TD3's values are 1 higher: mean 3.5 under yolo, 6 under yolo_raw (+71.4 %).
    td3_x = table[(table["controller"] == "td3") & (table["metric"] == "Xdif")].iloc[0]
    assert (td3_x["yolo_mean"], td3_x["yolo_raw_mean"]) == (3.5, 6.0)
    assert td3_x["change_pct_yolo_raw"] == pytest.approx(100 * 2.5 / 3.5)
    # The csv is the table; the markdown shows the same numbers.
    assert pd.read_csv(csv)["yolo_raw_mean"].tolist() == table["yolo_raw_mean"].tolist()
    text = md.read_text()
    assert text.startswith("# Perception ablation\n")
    assert ("| triangular | PD | Xdif (m) | 4 | 2.5 | 2 | 5 | -20.0 % "
            f"[{pd_x['ci_low_oracle']:+.1f}, {pd_x['ci_high_oracle']:+.1f}] | "
            "+100.0 % [+100.0, +100.0] |") in text
    assert "| triangular | TD3 | Xdif (m) | 4 | 3.5 | 3 | 6 | " in text
    assert "oracle vs yolo" in text and "yolo_raw vs yolo" in text


def test_undefined_intervals_say_why(tmp_path):
    one = write_ablation(metrics_files(tmp_path, {"oracle": [2.0], "yolo_raw": [3.0]}, [0],
                                       controllers=("pd",)),
                         "oracle", BOOT, tmp_path / "a.csv", tmp_path / "a.md")
    assert one["change_pct_yolo_raw"].tolist() == pytest.approx([50.0] * len(one))
    assert set(one["ci_note_yolo_raw"]) == {"one seed"} and one["ci_low_yolo_raw"].isna().all()
    zero = write_ablation(metrics_files(tmp_path, {"oracle": [0.0, 0.0], "yolo": [1.0, 2.0]},
                                        [0, 1], controllers=("pd",)),
                          "oracle", BOOT, tmp_path / "b.csv", tmp_path / "b.md")
    assert set(zero["ci_note_yolo"]) == {"perception oracle's mean is 0"}
    assert math.isnan(zero["change_pct_yolo"].iloc[0])
    assert "(no interval: one seed)" in (tmp_path / "a.md").read_text()


def test_runs_must_pair_by_seed_and_include_the_reference(tmp_path):
    runs = metrics_files(tmp_path)
    unpaired = [r for r in runs if not (r[0] == "oracle" and r[1].seed == 3)]
    with pytest.raises(ValueError, match="different seeds"):
        ablation_table(read_ablation_metrics(unpaired), "yolo", BOOT)
    with pytest.raises(ValueError, match="reference perception 'yolo'"):
        ablation_table(read_ablation_metrics([r for r in runs if r[0] != "yolo"]), "yolo", BOOT)


def test_the_studys_perception_is_the_reference_and_comes_first():
    assert load_config(ROOT / "config" / "config.yaml").ablation_perceptions == \
        ("yolo", "oracle", "yolo_raw")
    cfg = config_with(perception="yolo_raw", ablation={"perceptions": ["oracle"]})
    assert cfg.ablation_perceptions == ("yolo_raw", "oracle")


# --- the targets in the smoke DAG -------------------------------------------------------------


def dry_run(repo: Path, *targets: str) -> list[Job]:
    proc = subprocess.run([SNAKEMAKE, *targets, "-n", "--cores", "2", "--configfile",
                           "config/smoke.yaml"], cwd=repo, capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(repo / "src")}, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return parse_dry_run(proc.stdout + proc.stderr)


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    return copy_repo(tmp_path_factory.mktemp("repo"))


def count(jobs: list[Job]) -> dict[str, int]:
    return pd.Series([j.rule for j in jobs]).value_counts().to_dict()


def test_smoke_dag_of_the_ablation_target(repo):
    """Smoke config (perception oracle, one seed, four controllers, four trajectories): the
    study's 16 oracle runs are reused, yolo and yolo_raw fly 16 each, with the detector."""
    cfg = load_config(read_yaml(repo / "config" / "config.yaml", repo / "config" / "smoke.yaml"))
    runs = len(cfg.evaluate) * len(cfg.controllers) * len(cfg.seeds)
    assert (cfg.perception, runs) == ("oracle", 16)
    jobs = dry_run(repo, "ablation_perception")
    counts = count(jobs)
    assert counts["ablation_rollout"] == counts["ablation_metrics"] == 2 * runs
    # The study's own runs, on the evaluation trajectories only (no held-out one).
    assert counts["rollout"] == counts["metrics"] == runs
    assert {j.wildcards["trajectory"] for j in jobs if j.rule == "rollout"} == set(cfg.evaluate)
    assert counts["ablation_perception"] == 1
    # yolo and yolo_raw run the exported detector: its training and export are in the DAG.
    assert counts["train_detector"] == counts["export_detector"] == 1
    flown = {(j.wildcards["perception"], j.wildcards["trajectory"], j.wildcards["controller"],
              j.wildcards["seed"]) for j in jobs if j.rule == "ablation_rollout"}
    assert flown == {(p, t, c, str(s)) for p in ("yolo", "yolo_raw") for t in cfg.evaluate
                     for c in cfg.controllers for s in cfg.seeds}
    for job in jobs:
        if job.rule == "ablation_rollout":
            assert any(f.endswith("best.xml") for f in job.inputs)  # the exported detector
            folder = f"results/ablations/perception/{job.wildcards['perception']}/rollouts/"
            assert job.outputs[0].startswith(folder)
            if job.wildcards["controller"] == "pd_tuned":
                # The pd log it copies where the search kept the hand gains: the same
                # perception's, not the study's (whose perception is another).
                trajectory, seed = job.wildcards["trajectory"], job.wildcards["seed"]
                assert f"{folder}{trajectory}/pd/seed{seed}.csv" in job.inputs
                assert not any(f.startswith("results/rollouts/") for f in job.inputs)
    # Resources as every rule declares them (workflow/rules/resources.smk): a YOLO rollout's
    # time limit covers at least the oracle rollout's of the same trajectory.
    limit = {j.wildcards["trajectory"]: int(j.resources["runtime"])
             for j in jobs if j.rule == "rollout"}
    for job in jobs:
        if job.rule.startswith("ablation"):
            assert job.threads == 1 and int(job.resources["mem_mb"]) >= 1500
        if job.rule == "ablation_rollout":
            assert int(job.resources["runtime"]) >= limit[job.wildcards["trajectory"]]
    [table] = [j for j in jobs if j.rule == "ablation_perception"]
    assert "results/tables/ablation_perception.md" in table.outputs
    assert sum(f.startswith("results/metrics/") for f in table.inputs) == runs
    assert sum(f.startswith("results/ablations/perception/") for f in table.inputs) == 2 * runs
    # Nothing of it is in rule all.
    assert not any(j.rule.startswith("ablation") for j in dry_run(repo))


def test_the_report_takes_the_table_once_built(repo):
    target = "results/report/reproduction.md"
    table = repo / "results" / "tables" / "ablation_perception.md"
    [before] = [j for j in dry_run(repo, target) if j.rule == "report"]
    assert str(table.relative_to(repo)) not in before.inputs
    table.parent.mkdir(parents=True, exist_ok=True)
    table.write_text("# Perception ablation\n")
    try:
        [after] = [j for j in dry_run(repo, target) if j.rule == "report"]
    finally:
        table.unlink()
    assert str(table.relative_to(repo)) in after.inputs
