"""The whole DAG on the smoke config, run in a copy of the repository (the user's results/ is never
touched): it is killed twice mid-run and resumed, then every final target must exist, the tables
must have the expected rows, and a single figure must build alone.

The run is the session's `smoke_run` (tests/conftest.py: Ctrl-C, then a SIGKILL, then the
finishing run), so the DAG is executed once in all; the tests below read what it left, and those
that write in it (a figure rebuilt, the HTML report) do so in a copy of it.
"""

from __future__ import annotations

import base64
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import imageio.v2 as imageio
import pandas as pd
import pytest
from conftest import (
    NETNS,
    OFFLINE_DIR,
    OFFLINE_LOG,
    ROOT,
    copy_repo,
    environment,
    finished_outputs,
    in_progress,
    make_offline,
    run,
    snakemake,
    total_jobs,
)
from conftest import SNAKEMAKE as SNAKEMAKE  # for the modules that import it from here

from vtd3.analysis.claims import load_claims
from vtd3.analysis.figures.comparison import bar_figure_name
from vtd3.analysis.metrics import METRICS
from vtd3.config import load_config, read_yaml
from vtd3.sim.trajectories import CarPath


def test_interrupted_run_resumes_without_redoing_finished_jobs(smoke_run):
    assert smoke_run.planned_jobs > 0
    for killed, kept in zip(smoke_run.killed, smoke_run.kept, strict=True):
        assert killed, "a job was running when snakemake was interrupted"
        assert kept, "some jobs had finished before the interruption"
        for rel, mtime in kept.items():
            assert (smoke_run.repo / rel).stat().st_mtime_ns == mtime, f"{rel} was redone"
        for rel in killed:  # the interrupted jobs ran again and completed
            assert (smoke_run.repo / rel).exists(), rel
    assert 0 < smoke_run.resumed_jobs < smoke_run.planned_jobs
    # After a SIGKILL the lock stays; Snakemake says how to lift it (README: --unlock).
    assert "cannot be locked" in smoke_run.locked_message


def test_no_half_written_file_is_taken_as_done(smoke_run):
    # Jobs write to a hidden temporary sibling and rename it when complete; any such leftover of
    # a killed job is never an output, and every CSV that is an output parses whole.
    results = smoke_run.repo / "results"
    for csv in list((results / "rollouts").rglob("seed*.csv")) + list(results.glob("tables/*.csv")):
        assert not csv.name.startswith(".")
        assert len(pd.read_csv(csv)) > 0, csv
    assert not in_progress(smoke_run.repo)


def test_smoke_run_builds_every_final_target(smoke_run):
    repo = smoke_run.repo
    assert "Nothing to be done" in run(repo, "-n", timeout=120)
    cfg = load_config(read_yaml(repo / "config" / "config.yaml", repo / "config" / "smoke.yaml"))
    # metrics.csv holds every run, the held-out trajectories' too.
    n_runs = len(cfg.evaluate + cfg.heldout) * len(cfg.controllers) * len(cfg.seeds)
    for name in ["fig11_trajectories", "fig12_tracking", *map(bar_figure_name, cfg.evaluate),
                 "fig18_pd_front"]:
        for ext in ("png", "pdf"):
            assert (repo / "results" / "figures" / f"{name}.{ext}").stat().st_size > 0
    metrics = pd.read_csv(repo / "results" / "tables" / "metrics.csv")
    assert len(metrics) == n_runs
    # The searched PD (3 trials in the smoke config) and the held-out trajectory's runs.
    gains = json.loads((repo / "results" / "controller" / "pd_tuned" / "gains.json").read_text())
    assert gains["trials"] == cfg.pd_search.trials == 3 and len(gains["kp"]) == 2
    assert "pd_tuned" in set(metrics["controller"])
    for trajectory in cfg.heldout:
        for controller in cfg.controllers:
            assert (repo / "results" / "metrics" / trajectory / controller / "seed0.json").exists()
    assert set(metrics["controller"]) == set(cfg.controllers)
    summary = pd.read_csv(repo / "results" / "tables" / "summary.csv")
    assert len(summary) == len(cfg.evaluate) * len(METRICS)
    assert (summary["n_seeds"] == len(cfg.seeds)).all()
    both = {"pd", "td3"} <= set(cfg.controllers)
    assert summary["improvement_pct_vs_pd"].notna().all() == both
    # One seed defines no interval, so no claim is decided.
    assert summary["ci_low_vs_pd"].isna().all() == (len(cfg.seeds) < 2)
    claims = pd.read_csv(repo / "results" / "tables" / "claims.csv")
    assert claims["claim"].nunique() == len(load_claims(repo / "paper" / "claims.yaml").claims)
    if len(cfg.seeds) < 2:
        assert set(claims["verdict"]) <= {"undecided", "not evaluated"}
    report = (repo / "results" / "report" / "reproduction.md").read_text()
    assert "## Claims check" in report and "(../figures/fig12_tracking.png)" in report
    # The Training section's cost table: one row per rule behind the report, its job count.
    lines = report.splitlines()
    table = lines[lines.index("| rule | jobs | wall (min) | largest job (min) | CPU (min) | "
                              "peak memory (MB) |") + 2:]
    rows = [line.strip("| ").split(" | ") for line in table[:table.index("")]]
    costs = {cells[0]: int(cells[1]) for cells in rows}
    assert costs["rollout"] == costs["metrics"] == n_runs
    trained = [c for c in cfg.controllers if c.startswith("td3")]
    assert costs["train_td3"] == len(trained) * len(cfg.seeds) == 2
    assert costs["tune_pd"] == costs["tables"] == costs["pd_front"] == costs["matched"] == 1
    front_size = len(cfg.pd_front.kp) * len(cfg.pd_front.kd) * len(cfg.pd_front.beta)
    assert costs["pd_front_point"] == front_size == 2
    # PD's front: a row per member, evaluated trajectory and axis; each TD3 set against it.
    front = pd.read_csv(repo / "results" / "tables" / "front.csv")
    assert len(front) == front_size * len(cfg.evaluate) * 2
    matched = pd.read_csv(repo / "results" / "tables" / "matched.csv")
    assert len(matched) == len(trained) * len(cfg.evaluate) * 2
    assert "### Against PD's whole front" in report
    assert "**The same claims against PD's whole front at equal smoothness**" in report
    assert not {"report", "publish", "comparison_video", "video"} & set(costs)
    # The PD | TD3 | TD3 (paper) video of each trajectory in report.videos, seed 0: a frame per
    # control step, the three runs side by side, each camera view above its plan view.
    for trajectory in cfg.report.videos:
        with imageio.get_reader(comparison_video(repo, trajectory)) as reader:
            frames = [frame.shape for frame in reader]
        assert len(frames) == rollout_steps(cfg, trajectory)
        assert set(frames) == {(2 * cfg.camera.height, 3 * cfg.camera.width, 3)}
    # The smoke config never publishes under paper/.
    assert not (repo / "paper" / "results").exists()


def test_a_figure_builds_alone(smoke_run, tmp_path):
    repo = smoke_run.copy(tmp_path / "repo")
    target = "results/figures/fig12_tracking.png"
    assert "Nothing to be done" in run(repo, "-n", target, timeout=120)
    (repo / target).unlink()
    rebuilt = run(repo, target)
    assert re.search(r"^fig12_tracking\s+1$", rebuilt, flags=re.MULTILINE)
    assert total_jobs(rebuilt) == 1
    assert (repo / target).exists()


def comparison_video(repo: Path, trajectory: str) -> Path:
    return repo / "results" / "videos" / trajectory / "pd_vs_td3_seed0.mp4"


def rollout_steps(cfg, trajectory: str) -> int:
    duration = CarPath(cfg.trajectories[trajectory], cfg.vehicle).duration
    return math.ceil((duration + cfg.sim.end_hold_s) / cfg.sim.control_period_s)


def report_data(html: str, name: str) -> object:
    """One of the data objects Snakemake's report page embeds: `var NAME = {...};`."""
    found = re.search(rf'<script id="\w+">\s*var {name} = (.*?);\n', html)
    assert found, f"no {name} in the report"
    return json.loads(found.group(1))


def test_html_report_shows_every_figure_and_table_with_the_run_times(smoke_run, tmp_path):
    repo = smoke_run.copy(tmp_path / "repo")
    run(repo, "--report", "results/report.html", timeout=300)
    html = (repo / "results" / "report.html").read_text()
    results = report_data(html, "results")
    categories = report_data(html, "categories")
    shown = {path: category for category, subs in categories.items()
             for files in subs.values() for path in files}
    figures = sorted((repo / "results" / "figures").glob("*.png"))
    tables = sorted((repo / "results" / "tables").glob("*.csv")) + [
        repo / "results" / "tables" / "summary.md"]
    cfg = load_config(read_yaml(repo / "config" / "config.yaml", repo / "config" / "smoke.yaml"))
    # summary, metrics, improvement_range, claims, front, matched (csv), summary.md, and
    # generalisation.csv where the config holds trajectories out.
    assert len(figures) >= 12 and len(tables) == 7 + bool(cfg.heldout)
    for path in [*figures, *tables, repo / "results" / "report" / "reproduction.md"]:
        rel = path.relative_to(repo).as_posix()
        assert rel in results, f"{rel} is not in the report"
        entry = results[rel]
        assert len(entry["caption"]) > 80, rel
        # Embedded, so the page is self-contained: the file's bytes are in it.
        data = entry["data_uri"].split("base64,", 1)[1]
        assert base64.b64decode(data) == path.read_bytes(), rel
    # The categories follow the paper; each trajectory has its own bar figure's subcategory.
    assert set(categories) == {"Reproduction report", "Section 4.1 Perception",
                               "Section 4.2 TD3 training", "Section 4.3 Comparison"}
    assert shown["results/figures/fig09_detections.png"] == "Section 4.1 Perception"
    assert shown["results/figures/fig10_td3_training.png"] == "Section 4.2 TD3 training"
    assert shown["results/tables/summary.csv"] == "Section 4.3 Comparison"
    assert len(categories["Section 4.3 Comparison"]) == 1 + len(cfg.evaluate)
    for trajectory in cfg.evaluate:
        assert shown[f"results/figures/{bar_figure_name(trajectory)}.png"] == \
            "Section 4.3 Comparison"
    # The PD | TD3 videos, embedded, beside their trajectory's bar figure.
    for trajectory in cfg.report.videos:
        video = comparison_video(repo, trajectory)
        rel = video.relative_to(repo).as_posix()
        subcategory = categories["Section 4.3 Comparison"]
        [beside] = [files for files in subcategory.values()
                    if f"results/figures/{bar_figure_name(trajectory)}.png" in files]
        assert rel in beside
        assert results[rel]["mime_type"] == "video/mp4"
        assert base64.b64decode(results[rel]["data_uri"].split("base64,", 1)[1]) == \
            video.read_bytes()
        assert f"seed {cfg.seeds[0]}" in results[rel]["caption"]
    # Captions carry the run's numbers; the summary table is shown in its caption.
    assert f"seed {cfg.seeds[0]}" in results["results/figures/fig12_tracking.png"]["caption"]
    assert "| triangular | Xdif (m) |" in results["results/tables/summary.md"]["caption"]
    # The front page links the reproduction report.
    assert "showResultInfo('results/report/reproduction.md')" in html
    # Snakemake's runtime statistics: every job of the run, with its time.
    runtimes = report_data(html, "runtimes_spec")["data"]["values"]
    timed = {row["rule"] for row in runtimes if row["runtime"] > 0}
    assert {"rollout", "train_td3", "metrics", "tables", "report"} <= timed
    assert sum(row["rule"] == "rollout" for row in runtimes) == \
        (len(cfg.evaluate) + len(cfg.heldout)) * len(cfg.controllers) * len(cfg.seeds)


def test_the_terminal_shows_snakemakes_progress_and_the_logs_the_jobs(smoke_run):
    # The finishing run ran rollouts and trainings two at a time: none of their tqdm bars
    # reached the terminal, which shows Snakemake's own job progress.
    terminal = smoke_run.resumed_output
    assert re.search(r"^\d+ of \d+ steps \(\d+%\) done$", terminal, flags=re.MULTILINE)
    assert not re.search(r"\d+/\d+ \[[\d:]+<", terminal), "a progress bar reached the terminal"
    assert "it/s]" not in terminal
    logs = sorted((smoke_run.repo / "results" / "logs" / "rollout").glob("*.log"))
    flown = 0
    for log in logs:
        text = log.read_text()
        if "this is pd's flight; copying" in text:
            # A pd_tuned rollout whose search kept the hand gains copies pd's log, unflown.
            assert "_pd_tuned_" in log.name and "/pd/seed" in text, log
            continue
        # The bar's refreshes, in order, up to the last it drew (the bar is cleared at its end).
        steps = [int(n) for n in re.findall(r"rollout \w+:\s+\d+%\|[^|]*\| (\d+)/\d+", text)]
        assert len(steps) > 5 and steps == sorted(steps), log
        assert "rows, detected in" in text
        flown += 1
    assert flown >= len(logs) * 2 // 3  # pd and td3 always fly


def guard_log(repo: Path, log: Path | None = None) -> list[tuple[str, str]]:
    """(what, command line) of each line the offline guard wrote in the copy (or in `log`)."""
    path = log or repo / OFFLINE_DIR / OFFLINE_LOG
    lines = path.read_text().splitlines() if path.exists() else []
    return [(what, argv) for what, _, argv in (line.split("\t", 2) for line in lines)]


def test_the_smoke_run_ran_offline(smoke_run, tmp_path):
    # Every run of the fixture (the dry run, both interrupted ones and the finishing one) had
    # the guard in every Python process: snakemake itself and each job's script, whose temporary
    # copy Snakemake names .snakemake/scripts/tmpXXXX.<script>.py. The DAG finished (the
    # fixture's last run and "Nothing to be done" in test_smoke_run_builds_every_final_target)
    # with no connection or name lookup even tried.
    log = guard_log(smoke_run.repo)
    guarded = [argv for what, argv in log if what == "guarded"]
    assert any("snakemake" in argv and "--configfile" in argv for argv in guarded)
    scripts = {m.group(1) for argv in guarded
               if (m := re.search(r"\.snakemake/scripts/tmp\w+\.(\w+)\.py", argv))}
    cfg = load_config(read_yaml(smoke_run.repo / "config" / "config.yaml",
                                smoke_run.repo / "config" / "smoke.yaml"))
    expected = {p.stem for p in (ROOT / "workflow" / "scripts").glob("*.py")} - {"publish"}
    if cfg.env.box_noise == "none":
        expected -= {"fit_box_noise"}
    if cfg.perception != "yolo":  # nothing runs the exported detector (tests/test_export.py)
        expected -= {"export_detector"}
    expected -= {"ablation_table"}  # the perception ablation: its own target, not in rule all
    expected -= {"pi_vs_pd"}  # PI's front against PD's: its own target, not in rule all
    expected -= {"tune_pi"}  # pi_tuned's gains: only where pi_tuned is among the controllers
    assert expected <= scripts, f"jobs that ran without the guard: {expected - scripts}"
    assert [line for line in log if line[0] != "guarded"] == [], "a job tried the network"
    # The guard does refuse: an attempt from the same environment fails and is recorded (in a
    # log of its own, the shared run's being read-only).
    probe_log = tmp_path / OFFLINE_LOG
    probe = subprocess.run(
        [*NETNS, sys.executable, "-c",
         "import socket; socket.create_connection(('192.0.2.1', 80), timeout=5)"],
        cwd=smoke_run.repo, env={**environment(smoke_run.repo), "VTD3_OFFLINE_LOG": str(probe_log)},
        capture_output=True, text=True, timeout=60)
    assert probe.returncode != 0 and "refused by the offline test guard" in probe.stderr
    assert guard_log(smoke_run.repo, probe_log)[-1][0].startswith("refused socket.")


# --- kill -9 in the middle of a TD3 training and of a rollout (issue 14) ----------------------

# The jobs behind the tables: the TD3 training, the rollouts, their metrics, the tables and the
# claims check (the dataset, the detector and the figures do not feed them on the smoke config).
TABLE_TARGETS = ("results/tables/summary.md", "results/tables/claims.csv")
TRAINING = "results/controller/td3/seed0/model.zip"
KILL_POLL_S = 0.02
KILL_TIMEOUT_S = 400


def bar_progress(log: Path, desc: str, since: float) -> float:
    """How far the tqdm bar `desc` in a job's log has got (its last refresh, 0 to 1); 0 when the
    log is missing or older than `since` (a killed attempt's log, not yet restarted)."""
    try:
        if log.stat().st_mtime < since:
            return 0.0
        text = log.read_text(errors="replace")
    except FileNotFoundError:
        return 0.0
    refreshes = re.findall(rf"{desc}:\s+\d+%\|[^|]*\| (\d+)/(\d+)", text)
    return int(refreshes[-1][0]) / int(refreshes[-1][1]) if refreshes else 0.0


def started_jobs(terminal: str) -> dict[str, str]:
    """Each output of every job Snakemake started, as its terminal output lists them, and the
    job's rule."""
    jobs = {}
    for block in re.finditer(r"^(?:local)?rule (\w+):\n((?:    .*\n)*)", terminal, re.MULTILINE):
        outputs = re.search(r"^    output: (.*)$", block.group(2), re.MULTILINE)
        for path in outputs.group(1).split(", ") if outputs else ():
            jobs[path] = block.group(1)
    return jobs


def kill_when(repo: Path, ready: Callable[[set[str], float], str | None], out: Path
              ) -> tuple[str, set[str], str]:
    """Start `snakemake --cores 2` on the tables, poll every 20 ms and SIGKILL snakemake and all
    its jobs (the process group) once `ready(running outputs, start time)` names a running job;
    return that job's output, the outputs of every job that was running, and the terminal."""
    start = time.time()
    with out.open("w") as terminal:
        proc = subprocess.Popen(snakemake(repo, *TABLE_TARGETS), cwd=repo,
                                env=environment(repo), stdout=terminal,
                                stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + KILL_TIMEOUT_S
        while time.monotonic() < deadline and proc.poll() is None:
            target = ready(in_progress(repo), start)
            if target is not None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=60)
                return target, in_progress(repo), out.read_text()
            time.sleep(KILL_POLL_S)
        raise AssertionError(f"no job to kill (snakemake rc {proc.poll()}):\n"
                             f"{out.read_text()[-3000:]}")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def done_outputs(repo: Path) -> dict[str, int]:
    """finished_outputs without the hidden temporary siblings a killed job leaves behind."""
    return {rel: mtime for rel, mtime in finished_outputs(repo).items()
            if not Path(rel).name.startswith(".")}


@pytest.mark.slow
def test_kill_9_in_a_training_and_a_rollout_then_the_same_command_finishes(smoke_run, tmp_path):
    """`kill -9` of snakemake and its jobs in the middle of the TD3 training (past 20 % of its
    steps by the job's own progress bar), then, after `--unlock`, in the middle of a TD3 rollout
    (past 30 %); after `--unlock` the same command finishes, each run starts again exactly the
    jobs that were killed (and those not yet run), never one that had finished, and the tables
    are byte for byte those of an uninterrupted run of the same command in a fresh copy (and
    those of the session's smoke run, interrupted elsewhere)."""
    repo = copy_repo(tmp_path / "repo")
    make_offline(repo)
    fixture_killed = set().union(*smoke_run.killed)

    def training(running: set[str], since: float) -> str | None:
        log = repo / "results" / "logs" / "train_td3" / "seed0.log"
        if TRAINING in running and 0.2 <= bar_progress(log, "train td3", since) < 0.9:
            return TRAINING
        return None

    def rollout(running: set[str], since: float) -> str | None:
        for out in sorted(running - fixture_killed):
            found = re.fullmatch(r"results/rollouts/(\w+)/td3/seed0\.csv", out)
            log = repo / "results" / "logs" / "rollout" / f"{found[1]}_td3_seed0.log" \
                if found else None
            if log and 0.3 <= bar_progress(log, f"rollout {found[1]}", since) < 0.9:
                return out
        return None

    kills = []  # per kill: the job aimed at, the jobs killed, the terminal, what had finished
    for ready in (training, rollout):
        target, killed, terminal = kill_when(repo, ready, tmp_path / f"{ready.__name__}.txt")
        assert target in killed
        kills.append((target, killed, terminal, done_outputs(repo)))
        run(repo, "--unlock", timeout=120)
    final = run(repo, *TABLE_TARGETS)

    # Snakemake's own account of what each later run started: the killed jobs again, none that
    # had finished. The first kill's training is retrained by the second run, the rollout by the
    # third; a job killed beside the training may wait for the third run (the second is killed
    # at its TD3 rollout, whatever else the scheduler had not yet restarted).
    terminals = [kills[1][2], final]
    for i, (_, killed, _, finished) in enumerate(kills):
        started = set().union(*(started_jobs(t) for t in terminals[i:]))
        assert killed <= started, f"killed jobs not redone: {killed - started}"
        redone = set(finished) & started
        assert not redone, f"finished jobs were redone: {sorted(redone)}"
    assert started_jobs(kills[1][2])[TRAINING] == "train_td3"
    assert started_jobs(final)[kills[1][0]] == "rollout"
    for *_, finished in kills:  # and what had finished was left as it was
        for rel, mtime in finished.items():
            assert (repo / rel).stat().st_mtime_ns == mtime, f"{rel} was rewritten"
    assert "Nothing to be done" in run(repo, "-n", *TABLE_TARGETS, timeout=120)
    tables = sorted((repo / "results" / "tables").glob("*.csv"))
    # The claims are checked against PD's front too, so its table is built with them.
    assert [t.name for t in tables] == ["claims.csv", "front.csv", "generalisation.csv",
                                        "improvement_range.csv", "metrics.csv", "summary.csv"]
    reference = copy_repo(tmp_path / "uninterrupted")
    make_offline(reference)
    run(reference, *TABLE_TARGETS)
    for table in tables:
        for ref in (reference, smoke_run.repo):
            expected = (ref / "results" / "tables" / table.name).read_bytes()
            assert table.read_bytes() == expected, f"{table.name} differs from {ref.name}'s"
