"""The study on a cluster: the SLURM profile's dry run on config/paper.yaml (what each job asks the
scheduler for), the DAG's growth with seeds, and the jobs' progress kept out of the terminal.

The dry runs use `--executor slurm` as a cluster user would, so they need
snakemake-executor-plugin-slurm; the test extra installs it (`pip install -e '.[test]'` pulls
`.[slurm]`). A dry run submits nothing and calls no SLURM command. Each runs in a copy of the
repository without results/, so it plans every job of a fresh clone.
"""

from __future__ import annotations

import importlib.util
import math
import os
import re
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, copy_repo

from vtd3.config import TD3_CONTROLLERS, Config, load_config, read_yaml

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
PROFILE = "profiles/slurm"
PAPER = "config/paper.yaml"
ACCOUNT, PARTITION = "test-account", "test-partition"


@dataclass
class Job:
    """One job of a dry run, as Snakemake prints it."""

    rule: str
    inputs: list[str] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    wildcards: dict[str, str] = field(default_factory=dict)
    threads: int = 1
    resources: dict[str, str] = field(default_factory=dict)


def _pairs(text: str) -> dict[str, str]:
    return dict(item.split("=", 1) for item in text.split(", ") if "=" in item)


def parse_dry_run(text: str) -> list[Job]:
    """The jobs of `snakemake -n` output: a `rule NAME:` line, then its indented fields (threads
    printed only when above 1)."""
    jobs: list[Job] = []
    for line in text.splitlines():
        if found := re.match(r"^(?:local)?rule (\w+):$", line):
            jobs.append(Job(found.group(1)))
        elif jobs and (found := re.match(r"^    (\w+): (.*)$", line)):
            key, value = found.groups()
            job = jobs[-1]
            if key == "input":
                job.inputs = value.split(", ")
            elif key == "output":
                job.outputs = value.split(", ")
            elif key == "wildcards":
                job.wildcards = _pairs(value)
            elif key == "threads":
                job.threads = int(value)
            elif key == "resources":
                job.resources = _pairs(value)
    return jobs


def slurm_dry_run(repo: Path, *configfiles: str, targets: tuple[str, ...] = (),
                  config: tuple[str, ...] = ()) -> list[Job]:
    """The jobs of a dry run of the SLURM profile on `configfiles`, with `config` overrides
    (`--config KEY=VALUE`)."""
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        pytest.fail("snakemake-executor-plugin-slurm is missing: pip install -e '.[test]'")
    overrides = ["--config", *config] if config else []
    proc = subprocess.run(
        [SNAKEMAKE, *targets, "-n", "--workflow-profile", PROFILE, "--configfile", *configfiles,
         *overrides,
         "--default-resources", f"slurm_account={ACCOUNT}", f"slurm_partition={PARTITION}"],
        cwd=repo, env={**os.environ, "PYTHONPATH": str(repo / "src")}, capture_output=True,
        text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return parse_dry_run(proc.stdout + proc.stderr)


def slurm_dry_run_target(repo: Path, target: str) -> list[Job]:
    """The dry run of one target of the study (config/config.yaml)."""
    return slurm_dry_run(repo, "config/config.yaml", targets=(target,))


def study(*overlays: Path | str) -> Config:
    """The config the Snakefile sees: config/config.yaml with the overlays merged on top."""
    return load_config(read_yaml(ROOT / "config" / "config.yaml",
                                 *(ROOT / o if isinstance(o, str) else o for o in overlays)))


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    return copy_repo(tmp_path_factory.mktemp("repo"))


@pytest.fixture(scope="module")
def paper_jobs(repo) -> list[Job]:
    return slurm_dry_run(repo, PAPER)


def by_rule(jobs: list[Job], rule: str) -> list[Job]:
    found = [j for j in jobs if j.rule == rule]
    assert found, f"no {rule} job"
    return found


def test_profile_names_no_account_partition_or_rule():
    profile = yaml.safe_load((ROOT / PROFILE / "config.yaml").read_text())
    assert profile["executor"] == "slurm"
    # Resources come from the rules, account and partition from the user's command line.
    assert not {"set-resources", "set-threads", "default-resources"} & set(profile)
    assert not any("slurm_account" in str(v) or "slurm_partition" in str(v)
                   for v in profile.values())


def test_every_job_declares_memory_and_time_and_gets_the_users_account(paper_jobs):
    for job in paper_jobs:
        if job.rule == "all":  # no code: Snakemake never submits it
            continue
        assert int(job.resources["mem_mb"]) >= 1000, job
        assert int(job.resources["runtime"]) >= 10, job
        assert job.resources["slurm_account"] == ACCOUNT
        assert job.resources["slurm_partition"] == PARTITION
        # device auto (the default) asks for no GPU: the planner cannot know where a job lands.
        assert not {"gpu", "gres", "slurm_extra"} & set(job.resources), job


def test_detector_td3_and_rollout_resources(paper_jobs):
    cfg = study(PAPER)
    [detector] = by_rule(paper_jobs, "train_detector")
    assert detector.threads == cfg.detector.threads == 2
    # Measured on the reference machine with the study's detector (YOLOv8n, 416 px, batch 16):
    # 2.5 GB resident and 11.3 min for 22 epochs of 360 images (docs/study.md).
    assert int(detector.resources["mem_mb"]) >= 2500
    assert int(detector.resources["runtime"]) >= 11.3 * cfg.detector.epochs / 22

    trainings = by_rule(paper_jobs, "train_td3")
    assert sorted(int(j.wildcards["seed"]) for j in trainings) == sorted(cfg.seeds)
    for job in trainings:
        assert job.threads == 1
        assert int(job.resources["mem_mb"]) >= 1500
        assert int(job.resources["runtime"]) >= 10

    rollouts = by_rule(paper_jobs, "rollout")
    assert len(rollouts) == len(cfg.evaluate) * len(cfg.controllers) * len(cfg.seeds)
    minutes: dict[str, set[int]] = {}
    for job in rollouts:
        assert job.threads == 1
        assert int(job.resources["mem_mb"]) >= 1500
        minutes.setdefault(job.wildcards["trajectory"], set()).add(int(job.resources["runtime"]))
    # One limit per trajectory, whatever the seed or controller; the longest path (the sawtooth,
    # 109 s of car motion) gets more time than the shortest (the triangle, 53.5 s).
    assert all(len(m) == 1 for m in minutes.values()), minutes
    assert max(minutes["sawtooth"]) > max(minutes["triangular"])

    # A PD | TD3 video replays seed 0's two rollouts of its trajectory and draws every step.
    videos = by_rule(paper_jobs, "comparison_video")
    assert sorted(j.wildcards["trajectory"] for j in videos) == sorted(cfg.evaluate)
    for job in videos:
        assert job.wildcards["seed"] == str(cfg.seeds[0]) and job.threads == 1
        assert int(job.resources["runtime"]) > max(minutes[job.wildcards["trajectory"]])


# The jobs that run torch: the detector's training and Fig. 9 (and its box noise on the fast
# path), the TD3 trainings, and the rollouts, PD's front and videos that fly TD3 or the detector.
TORCH_RULES = {"train_detector", "fit_box_noise", "fig09_detections", "train_td3", "rollout",
               "pd_front_point", "comparison_video"}


def test_a_cuda_study_asks_a_gpu_for_its_torch_jobs_and_no_other(repo, paper_jobs):
    """The paper's recipe on a GPU (its detector runs in torch), planned on this host, which has
    no GPU: the planner reads the configured name and never asks CUDA."""
    jobs = slurm_dry_run(repo, PAPER, config=("device=cuda",))
    assert {j.rule for j in jobs} == {j.rule for j in paper_jobs}
    asked = {j.rule for j in jobs if "gpu" in j.resources}
    assert asked == TORCH_RULES - {"fit_box_noise"}  # the paper renders its training frames
    for job in jobs:
        if job.rule in asked:
            assert job.resources["gpu"] == "1", job
        assert not {"gres", "gpu_model", "slurm_extra"} & set(job.resources), job
    # The detector's time limit comes from a GPU's assumed pace, a tenth of the CPU's.
    [gpu], [cpu] = by_rule(jobs, "train_detector"), by_rule(paper_jobs, "train_detector")
    assert int(gpu.resources["runtime"]) < int(cpu.resources["runtime"]) / 5


def test_on_a_gpu_a_rollout_asks_for_one_only_where_it_runs_torch(repo, tmp_path):
    """With the oracle's boxes, a PD rollout runs no torch and asks for no GPU (nor does PD's
    front); TD3's does, as do the trainings and the detector's jobs, which the study still
    builds."""
    overlay = tmp_path / "cuda_oracle.yaml"
    overlay.write_text("device: cuda\nperception: oracle\n"
                       "detector: {runtime: torch, precision: fp32}\n")
    jobs = slurm_dry_run(repo, "config/config.yaml", str(overlay))
    rollouts = by_rule(jobs, "rollout")
    for job in rollouts:
        assert ("gpu" in job.resources) == job.wildcards["controller"].startswith("td3"), job
    assert {"pd", "td3", "td3_paper"} == {j.wildcards["controller"] for j in rollouts}
    asked = {j.rule for j in jobs if "gpu" in j.resources}
    assert asked == TORCH_RULES - {"pd_front_point"}
    for job in by_rule(jobs, "comparison_video"):  # PD | TD3: TD3 runs torch
        assert job.resources["gpu"] == "1"


@pytest.fixture(scope="module")
def study_jobs(repo) -> list[Job]:
    return slurm_dry_run(repo, "config/config.yaml")


def test_the_papers_camera_asks_for_more_time_than_the_study(paper_jobs, study_jobs):

    def limit(jobs: list[Job], rule: str) -> int:
        return max(int(j.resources["runtime"]) for j in by_rule(jobs, rule))

    # 1280 x 720 frames take four times as long to render as 640 x 360.
    assert limit(paper_jobs, "rollout") > limit(study_jobs, "rollout")
    assert limit(paper_jobs, "render_dataset") > limit(study_jobs, "render_dataset")


def test_pd_search_heldout_and_front_resources(repo, study_jobs, tmp_path):
    """The PD search (where pd_tuned is flown), the study's held-out rollouts and PD's front
    declare threads, memory and a time limit that follow the config."""
    cfg = study()
    assert "pd_tuned" not in cfg.controllers and not [j for j in study_jobs
                                                      if j.rule == "tune_pd"]
    overlay = tmp_path / "tuned.yaml"
    overlay.write_text("controllers: [pd, pd_tuned, td3]\n")
    tuned_jobs = slurm_dry_run(repo, "config/config.yaml", str(overlay))
    [search] = by_rule(tuned_jobs, "tune_pd")
    assert search.threads == 1 and int(search.resources["mem_mb"]) >= 1500
    # 40 trials x 2 paths of 247 control steps at 9 ms of physics: 178 s, three times over
    # plus the 10-minute allowance.
    assert cfg.pd_search.trials * cfg.pd_search.paths == 80
    assert int(search.resources["runtime"]) == math.ceil((600 + 3 * 80 * 247 * 0.009) / 60)
    rollouts = by_rule(study_jobs, "rollout")
    assert len(rollouts) == ((len(cfg.evaluate) + len(cfg.heldout)) * len(cfg.controllers)
                             * len(cfg.seeds))
    limit = {j.wildcards["trajectory"]: int(j.resources["runtime"]) for j in rollouts}
    # The circle's ten legs are the longest rollout (183 s of car motion).
    assert limit["circle"] == max(limit.values()) > limit["polyline"]
    tuned = [j for j in by_rule(tuned_jobs, "rollout") if j.wildcards["controller"] == "pd_tuned"]
    assert len(tuned) == (len(cfg.evaluate) + len(cfg.heldout)) * len(cfg.seeds)
    assert all("results/controller/pd_tuned/gains.json" in j.inputs for j in tuned)
    # pd's log of the same run, which a pd_tuned rollout copies where the search kept the
    # hand gains.
    assert all(f"results/rollouts/{j.wildcards['trajectory']}/pd/seed{j.wildcards['seed']}.csv"
               in j.inputs for j in tuned)

    points = by_rule(study_jobs, "pd_front_point")
    assert len(points) == len(cfg.pd_front.kp) * len(cfg.pd_front.beta) == 12
    for job in (*points, *by_rule(study_jobs, "pd_front"), *by_rule(study_jobs, "matched"),
                *by_rule(study_jobs, "fig18_pd_front")):
        assert job.threads == 1 and int(job.resources["mem_mb"]) >= 1500
    # A point flies all four evaluation trajectories: more time than one rollout of any.
    evaluated = max(v for t, v in limit.items() if t in cfg.evaluate)
    assert int(points[0].resources["runtime"]) > evaluated


def expected_jobs(cfg: Config) -> int:
    """The job count of a fresh clone's `rule all`, from the rules: a rollout and its metrics per
    (trajectory, controller, seed), held-out trajectories included, a training per TD3
    controller and seed, the PD search where pd_tuned runs, a job per member of PD's front, and
    a fixed number of the rest."""
    runs = (len(cfg.evaluate) + len(cfg.heldout)) * len(cfg.controllers) * len(cfg.seeds)
    yolo = cfg.perception == "yolo"
    trained = [c for c in cfg.controllers if c in TD3_CONTROLLERS]
    per_seed = len(cfg.seeds) * len(trained)  # train_td3 of each TD3 controller
    # render_dataset, train_detector, fig07, fig08, fig09 (+ fit_box_noise on the fast path,
    # + export_detector unless the detector runs in torch)
    fast_path_noise = cfg.env.box == "projected" and cfg.env.box_noise == "detector"
    exported = cfg.detector.runtime != "torch"
    perception = (5 + fast_path_noise + exported) if yolo else 0
    # fig10 and fig17 of each TD3 controller (fig10_td3_training, fig17_policy_map; td3_paper's)
    td3_figures = 2 * len(trained)
    # fig11, fig12, one bar figure per trajectory, tables, claims_check, report, all
    comparison = 2 + len(cfg.evaluate) + 3 + 1
    search = "pd_tuned" in cfg.controllers  # tune_pd
    # pd_front_point per member, pd_front, fig18_pd_front, and matched where a TD3 runs
    front = (len(cfg.pd_front.kp) * len(cfg.pd_front.kd) * len(cfg.pd_front.beta) + 2
             + bool(trained))
    # One PD | TD3 video per trajectory of report.videos (default: every evaluated one), where
    # both controllers run.
    shown = cfg.evaluate if cfg.report.videos is None else cfg.report.videos
    videos = len(shown) if {"pd", "td3"} <= set(cfg.controllers) else 0
    return (2 * runs + per_seed + perception + td3_figures + comparison + search + front
            + videos)


def ancestors(jobs: list[Job]) -> dict[int, set[int]]:
    """For each job (by index), every job it waits for, through the files they exchange."""
    producer = {out: i for i, job in enumerate(jobs) for out in job.outputs}
    direct = {i: {producer[f] for f in job.inputs if f in producer} for i, job in enumerate(jobs)}
    found: dict[int, set[int]] = {}

    def visit(i: int) -> set[int]:
        if i not in found:
            found[i] = set()
            for parent in direct[i]:
                found[i] |= {parent} | visit(parent)
        return found[i]

    for i in range(len(jobs)):
        visit(i)
    return found


def test_twenty_seeds_grow_the_dag_linearly_and_gather_only_at_the_comparison(repo, tmp_path):
    overlay = tmp_path / "seeds20.yaml"
    overlay.write_text("seeds: [" + ", ".join(map(str, range(20))) + "]\n")
    cfg = study(PAPER, overlay)
    assert len(cfg.seeds) == 20 and len(cfg.evaluate) == 4 and len(cfg.controllers) == 2
    jobs = slurm_dry_run(repo, PAPER, str(overlay))
    # 2 x 4 x 2 x 20 rollouts and metrics, 20 trainings and 36 jobs whatever the seeds: 4 of
    # them the videos, 15 PD's front (12 members, the table, Fig. 18 and the matched table; the
    # paper's recipe renders its training frames, so it fits no box noise, and never publishes).
    assert len(jobs) == expected_jobs(cfg) == 2 * 4 * 2 * 20 + 20 + 36
    rollouts = by_rule(jobs, "rollout")
    assert len({tuple(sorted(j.wildcards.items())) for j in rollouts}) == 4 * 2 * 20

    # A per-run job waits only for its own seed's training and the shared perception stages:
    # no rollout, metrics or training waits for another seed's or another run's job.
    before = ancestors(jobs)
    for i, job in enumerate(jobs):
        if job.rule not in ("train_td3", "rollout", "metrics"):
            continue
        for j in before[i]:
            other = jobs[j]
            assert other.rule not in ("rollout", "metrics") or other.wildcards == job.wildcards
            if other.rule == "train_td3":
                assert other.wildcards["seed"] == job.wildcards["seed"], (job, other)
    # Only the comparison gathers every run, and it is the last stage.
    every_run = {i for i, j in enumerate(jobs) if j.rule == "metrics"}
    gatherers = {jobs[i].rule for i in range(len(jobs)) if every_run <= before[i]}
    assert gatherers == {"tables", "claims_check", "fig18_pd_front", "matched", "report", "all"}
    # A trajectory's bar figure (Figs. 13-16) gathers that trajectory's runs alone.
    for i, job in enumerate(jobs):
        if job.rule == "fig_bars":
            runs = [jobs[j] for j in before[i] if jobs[j].rule == "metrics"]
            assert len(runs) == 2 * 20
            assert {r.wildcards["trajectory"] for r in runs} == {
                job.wildcards["bar_figure"].split("_", 1)[1]}
    # Fig. 12 shows one seed: it waits for that seed's 8 rollouts, not for all 160.
    [fig12] = [i for i, j in enumerate(jobs) if j.rule == "fig12_tracking"]
    assert sum(jobs[j].rule == "rollout" for j in before[fig12]) == 4 * 2


PROGRESS_JOB = """
import ctypes, sys
from tqdm import tqdm
from vtd3.jobs import job_log
with job_log(sys.argv[1]) as log:
    log.info("start")
    for _ in tqdm(range(50), desc="rollout square", mininterval=0, leave=False):
        pass
    print("a print")
    ctypes.CDLL(None).puts(b"a C library's line")
    log.info("done")
"""


def test_a_jobs_progress_bar_and_prints_go_to_its_log_not_the_terminal(tmp_path):
    script, log = tmp_path / "job.py", tmp_path / "logs" / "job.log"
    script.write_text(PROGRESS_JOB)
    proc = subprocess.run([sys.executable, str(script), str(log)], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(ROOT / "src")}, timeout=120,
                          check=True)
    assert proc.stdout == "" and proc.stderr == ""
    text = log.read_text()
    # Every refresh of the bar, in order, then the lines printed from Python and from C.
    refreshes = re.findall(r"rollout square:\s+(\d+)%", text)
    assert refreshes[0] == "0" and refreshes[-1] == "100" and len(refreshes) > 10
    assert refreshes == sorted(refreshes, key=int)
    for line in ("INFO vtd3: start", "a print", "a C library's line", "INFO vtd3: done"):
        assert line in text
    assert text.index("INFO vtd3: start") < text.index("a print") < text.index("INFO vtd3: done")
