"""Publishing under paper/results/: only the committed study config's run, copied in results/'s
layout (src/vtd3/analysis/publish.py)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, copy_repo
from test_cluster import parse_dry_run

from vtd3.analysis.publish import (
    STUDY_CONFIG,
    NotTheStudyError,
    check_study_config,
    differences,
    publish,
    published_path,
)
from vtd3.config import load_config, merge, read_yaml, validate

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def test_equal_configs_have_no_difference():
    cfg = validate(read_yaml(ROOT / STUDY_CONFIG))
    assert differences(cfg, validate(read_yaml(ROOT / STUDY_CONFIG))) == []


def test_a_differing_nested_key_is_named_with_its_path():
    study = {"seeds": [0, 1], "td3": {"gradient_steps": 4, "caps": {"temporal": 0.1}},
             "device": "auto"}
    run = {"seeds": [0, 1, 2], "td3": {"gradient_steps": 4, "caps": {"temporal": 0.2}},
           "device": "auto", "extra": 1}
    # A list is named as a whole; a key only one side has is named too.
    assert differences(run, study) == ["extra", "seeds", "td3.caps.temporal"]
    assert differences(study, run) == ["extra", "seeds", "td3.caps.temporal"]
    # A mapping against a scalar is a difference of that key, not of its children.
    assert differences({"td3": 1}, {"td3": {"a": 1}}) == ["td3"]


def git(repo: Path, *args: str) -> None:
    subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=repo,
                   check=True, capture_output=True)


@pytest.fixture
def study_repo(tmp_path) -> Path:
    """A git repository whose committed config/config.yaml is the study's."""
    (tmp_path / "config").mkdir()
    (tmp_path / STUDY_CONFIG).write_text((ROOT / STUDY_CONFIG).read_text())
    git(tmp_path, "init", "-q")
    git(tmp_path, "add", STUDY_CONFIG)
    git(tmp_path, "commit", "-qm", "study")
    return tmp_path


def test_the_committed_study_config_may_publish(study_repo):
    check_study_config(validate(read_yaml(study_repo / STUDY_CONFIG)), study_repo)


def test_an_overlay_is_refused_with_the_keys_it_changes(study_repo):
    study = read_yaml(study_repo / STUDY_CONFIG)
    run = validate(merge(study, {"seeds": [0, 1], "td3": {"gradient_steps": 7}}))
    with pytest.raises(NotTheStudyError, match=r"differs from config/config\.yaml at HEAD in "
                                               r"seeds, td3\.gradient_steps\."):
        check_study_config(run, study_repo)


def test_a_run_of_the_study_in_a_folder_of_its_own_may_publish_and_an_overlay_there_not(
        study_repo):
    study = read_yaml(study_repo / STUDY_CONFIG)
    check_study_config(validate(merge(study, {"results": "runs/b"})), study_repo)
    with pytest.raises(NotTheStudyError, match=r"in seeds\."):
        check_study_config(validate(merge(study, {"results": "runs/b", "seeds": [0]})),
                           study_repo)


def test_a_value_equal_to_the_schemas_default_is_no_difference(study_repo):
    # The run's config and the committed one are compared after validation: a default
    # written out is the default left out.
    study = read_yaml(study_repo / STUDY_CONFIG)
    validated = validate(study)
    key = next(k for k in validated if k not in study)
    check_study_config(validate(merge(study, {key: validated[key]})), study_repo)


def test_uncommitted_changes_to_the_study_config_are_refused(study_repo):
    run = validate(read_yaml(study_repo / STUDY_CONFIG))
    with open(study_repo / STUDY_CONFIG, "a") as fh:
        fh.write("# an edit not committed\n")
    with pytest.raises(NotTheStudyError, match="has changes not committed"):
        check_study_config(run, study_repo)


def test_outside_a_git_repository_nothing_is_published(tmp_path):
    with pytest.raises(NotTheStudyError, match="as committed"):
        check_study_config(validate(read_yaml(ROOT / STUDY_CONFIG)), tmp_path)


def test_publish_copies_into_the_same_layout_and_removes_an_earlier_runs_files(tmp_path):
    results, published = tmp_path / "results", tmp_path / "paper" / "results"
    sources = [results / "figures" / "f.png", results / "rollouts" / "square" / "pd" / "seed0.csv"]
    for i, src in enumerate(sources):
        src.parent.mkdir(parents=True, exist_ok=True)
        src.write_bytes(b"file %d" % i)
    earlier = [published / "figures" / "f.png", published / "figures" / "fig18.png",
               published / "pd_front" / "point0.json"]
    for path in earlier:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"an earlier run's")
    removed = publish(sources, results, published)
    for i, src in enumerate(sources):
        dst = published_path(src, results, published)
        assert dst == published / src.relative_to(results)
        assert dst.read_bytes() == b"file %d" % i
    # The earlier run's files this one did not build are gone, their emptied folder with them.
    assert removed == earlier[1:]
    assert sorted(p.relative_to(published).as_posix() for p in published.rglob("*")) == [
        "figures", "figures/f.png", "rollouts", "rollouts/square", "rollouts/square/pd",
        "rollouts/square/pd/seed0.csv"]
    assert not [p for p in published.rglob("*") if re.search(r"tmp", p.name)]


# --- rule publish on the smoke DAG, dry runs in a copy whose committed study config is the smoke
# config (config/config.yaml with config/smoke.yaml merged on top) -------------------------------


@pytest.fixture(scope="module")
def smoke_study(tmp_path_factory) -> Path:
    repo = copy_repo(tmp_path_factory.mktemp("repo"))
    smoke = read_yaml(repo / STUDY_CONFIG, repo / "config" / "smoke.yaml")
    (repo / STUDY_CONFIG).write_text(yaml.safe_dump(smoke, sort_keys=False))
    git(repo, "init", "-q")
    git(repo, "add", STUDY_CONFIG)
    git(repo, "commit", "-qm", "the smoke config as the study")
    return repo


def dry_run(repo: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([SNAKEMAKE, "-n", "publish", *args], cwd=repo, capture_output=True,
                          text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(repo / "src")})


def test_publish_carries_the_small_files_figures_are_drawn_from(smoke_study):
    proc = dry_run(smoke_study)
    assert proc.returncode == 0, proc.stderr[-4000:]
    [job] = [j for j in parse_dry_run(proc.stdout + proc.stderr) if j.rule == "publish"]
    cfg = load_config(read_yaml(smoke_study / STUDY_CONFIG))
    runs = len(cfg.evaluate + cfg.heldout) * len(cfg.controllers) * len(cfg.seeds)
    files = set(job.inputs)
    assert len([f for f in files if re.fullmatch(r"results/rollouts/.+/seed\d+\.csv", f)]) == runs
    assert len([f for f in files if f.startswith("results/metrics/")]) == runs
    assert {"results/controller/td3/seed0/model.zip", "results/controller/td3/seed0/training.csv",
            "results/controller/pd_tuned/gains.json", "results/controller/pd_tuned/trials.csv",
            "results/report/reproduction.md", "results/tables/metrics.csv",
            "results/figures/fig12_tracking.png", "results/figures/fig14_square.pdf"} <= files
    # Never the large files, nor what the figures are not drawn from: the dataset, the
    # detector's weights and export, the videos, the logs; and no detector file where the
    # rollouts did not run the detector (the smoke config's oracle boxes).
    assert not [f for f in files if f.startswith(("results/dataset/", "results/detector/",
                                                  "results/videos/", "results/logs/"))]
    assert not [f for f in files if f.endswith((".pt", ".mp4", ".provenance.json"))]


def test_an_overlay_is_refused_before_any_job_with_the_keys_it_changes(smoke_study, tmp_path):
    overlay = tmp_path / "mine.yaml"
    overlay.write_text("td3:\n  gradient_steps: 7\n")
    for args, keys in ((["--configfile", str(overlay)], "td3.gradient_steps"),
                       (["--config", "device=cpu"], "device")):
        proc = dry_run(smoke_study, *args)
        assert proc.returncode != 0
        out = proc.stdout + proc.stderr
        assert f"differs from config/config.yaml at HEAD in {keys}." in out, out[-3000:]
        assert "Job stats" not in out  # refused while the DAG is built: nothing planned
