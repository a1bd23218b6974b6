"""Redrawing from paper/results/ alone (workflow/rules/redraw.smk), in a copy of the repository
whose paper/results/ this test builds itself: the study's own rules draw Fig. 12, Fig. 14 and the
tables from small fixture files under results/ (rollout logs and metrics, nothing flown), these
are published in results/'s layout by the function rule publish runs, results/ is deleted, and
the redraw rules draw them again from paper/results/. The redrawn PNGs have the published
pixels and the tables their bytes; each redraw plans its own job alone and writes nothing outside
results/redraw/."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from collections import Counter
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pandas as pd
import pytest
from conftest import copy_repo
from test_cluster import parse_dry_run

from vtd3.analysis.metrics import DIAGNOSTICS, METRICS
from vtd3.analysis.publish import publish
from vtd3.config import load_config
from vtd3.jobs import write_json

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
FIGURES = ("figures/fig12_tracking.png", "figures/fig14_square.png")
TABLES = ("tables/metrics.csv", "tables/summary.md", "tables/summary.csv")


def snakemake(repo: Path, *args: str) -> str:
    proc = subprocess.run([SNAKEMAKE, "--cores", "1", *args], cwd=repo, capture_output=True,
                          text=True, timeout=600,
                          env={**os.environ, "PYTHONPATH": str(repo / "src")})
    assert proc.returncode == 0, f"snakemake {' '.join(args)}:\n{proc.stderr[-4000:]}"
    return proc.stdout + proc.stderr


def job_counts(output: str) -> Counter[str]:
    """The jobs a dry run plans, by rule."""
    return Counter(job.rule for job in parse_dry_run(output))


def rollout_log(rng: np.random.Generator) -> pd.DataFrame:
    """The columns of a rollout log that Fig. 12 draws, on a made-up flight."""
    t = np.arange(0.0, 20.0, 0.05)
    car = np.column_stack([np.cos(t / 5), np.sin(t / 5)]) * 40
    drone = car - [0, 40] + rng.normal(0, 0.5, car.shape)
    return pd.DataFrame({"t": t, "vehicle_x": car[:, 0], "vehicle_y": car[:, 1],
                         "drone_x": drone[:, 0], "drone_y": drone[:, 1],
                         "drone_z": 20 + rng.normal(0, 0.1, len(t)),
                         "drone_vx": np.gradient(drone[:, 0], t),
                         "drone_vy": np.gradient(drone[:, 1], t)})


def write_fixtures(repo: Path) -> None:
    """results/rollouts/ for Fig. 12 (every evaluated trajectory and controller, the first
    seed) and results/metrics/ for the tables (every run of the study config)."""
    cfg = load_config(repo / "config" / "config.yaml")
    rng = np.random.default_rng(0)
    for trajectory in cfg.evaluate:
        for controller in cfg.controllers:
            path = repo / "results" / "rollouts" / trajectory / controller / "seed0.csv"
            path.parent.mkdir(parents=True, exist_ok=True)
            rollout_log(rng).to_csv(path, index=False)
    for trajectory in cfg.evaluate + cfg.heldout:
        for controller in cfg.controllers:
            for seed in cfg.seeds:
                values = {m: float(rng.uniform(0.5, 2.0)) for m in METRICS}
                write_json(repo / "results" / "metrics" / trajectory / controller
                           / f"seed{seed}.json", {**values, **dict.fromkeys(DIAGNOSTICS, 0.0)})


def tree(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def published(tmp_path_factory) -> Path:
    """A copy of the repository whose paper/results/ holds Figs. 12 and 14 and the tables as
    the study's rules drew them from the fixtures, with the files they were drawn from, and
    which has no results/ and no .snakemake/ (a fresh clone of a published run)."""
    repo = copy_repo(tmp_path_factory.mktemp("repo"))  # without paper/results/
    write_fixtures(repo)
    # The fixtures stand in for the rollouts and metrics jobs: only the drawing rules may run.
    snakemake(repo, *(f"results/{f}" for f in FIGURES + TABLES),
              "--allowed-rules", "tables", "fig_bars", "fig12_tracking")
    results = repo / "results"
    sources = [p for p in results.rglob("*") if p.is_file() and "logs" not in p.parts
               and "benchmarks" not in p.parts and p.suffix in (".csv", ".json", ".png", ".md")
               and not p.name.endswith(".provenance.json")]
    publish(sources, results, repo / "paper" / "results")
    shutil.rmtree(results)
    shutil.rmtree(repo / ".snakemake")
    return repo


def test_a_redraw_plans_its_own_jobs_alone(published):
    targets = [f"results/redraw/{f}" for f in FIGURES]
    planned = job_counts(snakemake(published, "-n", *targets))
    assert planned == {"redraw_fig12_tracking": 1, "redraw_fig_bars": 1}
    # `redraw` draws what the published files allow: Fig. 11 (the config's alone), Figs. 12 to
    # 16 and the tables; not Figs. 8, 10, 17, 18, the claims (checked against PD's front too),
    # the matched table or the ablation, whose files this tree lacks.
    every = job_counts(snakemake(published, "-n", "redraw"))
    assert every == {"redraw": 1, "redraw_fig11_trajectories": 1, "redraw_fig12_tracking": 1,
                     "redraw_fig_bars": 4, "redraw_tables": 1}


def test_redrawn_figures_and_tables_are_the_published_ones(published):
    paper = published / "paper" / "results"
    before = tree(paper)
    snakemake(published, *(f"results/redraw/{f}" for f in FIGURES + TABLES))
    for name in FIGURES:
        drawn = imageio.imread(published / "results" / "redraw" / name)
        assert drawn.shape == imageio.imread(paper / name).shape
        # The same data through the same script and matplotlib: the same pixels exactly.
        assert np.array_equal(drawn, imageio.imread(paper / name)), name
    for name in TABLES:
        assert (published / "results" / "redraw" / name).read_bytes() == \
            (paper / name).read_bytes(), name
    # Nothing outside results/redraw/ was written, paper/results/ least of all.
    assert tree(paper) == before
    written = [p.relative_to(published).as_posix() for p in (published / "results").rglob("*")
               if p.is_file()]
    assert written and all(w.startswith("results/redraw/") for w in written)
