"""Snakemake's between-workflow cache for the work done once per config (workflow/cache.py).

The key's fingerprint with numbers: the same tree gives the same value, a change of the library
or the schema another, a file no job reads none. Which rules a run caches. And the smoke DAG run
twice, in two fresh copies of the repository sharing one cache folder, back to back: the first
builds and stores the cached rules' outputs, the second takes them from the cache (links into
the folder, the log says so, no job log written) and ends with the same tables, byte for byte.
"""

from __future__ import annotations

import filecmp
import os
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from conftest import ROOT, RUN_TIMEOUT_S, copy_repo, environment, make_offline, snakemake

from workflow.cache import (
    CACHED_RULES,
    LOCATION,
    cached_rules,
    code_fingerprint,
    installed_packages,
    source_digest,
)


def small_tree(root: Path) -> Path:
    for rel, text in (("src/vtd3/__init__.py", ""), ("src/vtd3/sim/world.py", "G = 9.81\n"),
                      ("config/schema.yaml", "seeds: {}\n"), ("README.md", "# vtd3\n")):
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    return root


def test_the_same_tree_gives_the_same_fingerprint_and_an_edit_of_what_jobs_read_another(
        tmp_path):
    a, b = small_tree(tmp_path / "a"), small_tree(tmp_path / "b")
    assert source_digest(a) == source_digest(b)
    assert code_fingerprint(a) == code_fingerprint(b)
    before = source_digest(a)
    (a / "README.md").write_text("# another text\n")  # no job reads it
    assert source_digest(a) == before
    (a / "src/vtd3/sim/world.py").write_text("G = 9.80665\n")
    assert source_digest(a) != before
    (b / "config/schema.yaml").write_text("seeds: {type: array}\n")
    assert source_digest(b) not in (before, source_digest(a))
    # A module moved is another tree, its bytes unchanged.
    c = small_tree(tmp_path / "c")
    (c / "src/vtd3/sim/world.py").rename(c / "src/vtd3/world.py")
    assert source_digest(c) != before


def test_the_fingerprint_of_this_repository_covers_its_library_and_packages():
    fingerprint = code_fingerprint(ROOT)
    assert set(fingerprint) == {"source", "packages", "python", "platform"}
    assert len(fingerprint["source"]) == len(fingerprint["packages"]) == 64
    packages = installed_packages()
    names = {p.split("==")[0] for p in packages}
    assert {"torch", "ultralytics", "pybullet", "stable-baselines3", "numpy"} <= names
    assert len(names) == len(packages)  # each distribution once


def test_a_run_caches_the_rules_its_cache_option_names_where_a_cache_folder_is_set():
    folder = {LOCATION: "/tmp/cache"}
    assert cached_rules(None, folder) == frozenset()  # no --cache
    assert cached_rules([], folder) == frozenset(CACHED_RULES)  # --cache alone
    assert cached_rules(["train_td3", "tables"], folder) == {"train_td3"}
    # --cache without SNAKEMAKE_OUTPUT_CACHE: Snakemake caches nothing; the rules keep their
    # benchmarks.
    assert cached_rules([], {}) == cached_rules([], {LOCATION: ""}) == frozenset()


# The cached rules of the smoke DAG and each job's log, and the OpenVINO export asked for beside
# rule all (the smoke perception, the oracle, flies no detector): every cached rule the smoke
# config can run. fit_box_noise needs a detector that finds cars, which one epoch does not give.
EXPORT = "results/detector/export_metrics.json"
CACHED_JOBS = {
    "results/dataset/provenance.json": "results/logs/dataset/render_dataset.log",
    "results/detector/provenance.json": "results/logs/detector/train_detector.log",
    "results/detector/export_provenance.json": "results/logs/detector/export_detector.log",
    "results/controller/td3/seed0/provenance.json": "results/logs/train_td3/seed0.log",
    "results/controller/td3_paper/seed0/provenance.json": "results/logs/train_td3_paper/seed0.log",
}


@dataclass
class Clone:
    repo: Path
    output: str
    seconds: float


def cached_run(repo: Path, cache: Path | None, *args: str,
               timeout: float = RUN_TIMEOUT_S) -> Clone:
    """Snakemake in `repo` on the smoke config with `args`, offline, the cache folder `cache`
    (None: SNAKEMAKE_OUTPUT_CACHE unset)."""
    env = environment(repo)
    env.pop(LOCATION, None)
    env.update({LOCATION: str(cache)} if cache else {})
    start = time.perf_counter()
    proc = subprocess.run(snakemake(repo, *args), cwd=repo, env=env, capture_output=True,
                          text=True, timeout=timeout)
    seconds = time.perf_counter() - start
    assert proc.returncode == 0, f"{proc.stdout[-3000:]}\n{proc.stderr[-6000:]}"
    return Clone(repo, proc.stdout + proc.stderr, seconds)


def test_a_dry_run_caches_only_with_the_cache_option_and_says_nothing_of_it_without(tmp_path):
    """Without --cache: no warning of rules eligible for a cache, every benchmark as always.
    With it: the cached rules' outputs go to the cache and their jobs have no benchmark."""
    repo = copy_repo(tmp_path / "repo")
    plain = cached_run(repo, None, "-n", timeout=120).output
    assert "eligible for caching" not in plain and "between-workflow" not in plain
    assert "benchmark: results/benchmarks/train_td3/seed0.tsv" in plain
    assert "benchmark: results/benchmarks/dataset/render_dataset.tsv" in plain
    on = cached_run(repo, tmp_path / "cache", "-n", "--cache", timeout=120).output
    for output in ("results/dataset/data.yaml", "results/detector/weights/best.pt",
                   "results/controller/td3/seed0/model.zip",
                   "results/controller/td3_paper/seed0/model.zip"):
        assert f"Output file {output} will be written to global between-workflow cache." in on
    assert "benchmark: results/benchmarks/train_td3/" not in on
    assert "benchmark: results/benchmarks/dataset/" not in on
    assert "benchmark: results/benchmarks/rollout/" in on  # the rules not cached keep theirs
    # --cache without a cache folder: Snakemake's own warning, and the run as without --cache.
    unset = cached_run(repo, None, "-n", "--cache", timeout=120).output
    assert "no cache location specified" in unset
    assert "benchmark: results/benchmarks/train_td3/seed0.tsv" in unset


@pytest.fixture(scope="module")
def clones(tmp_path_factory) -> tuple[Clone, Clone, Path]:
    cache = tmp_path_factory.mktemp("cache")
    first = copy_repo(tmp_path_factory.mktemp("first"))
    make_offline(first)
    a = cached_run(first, cache, "all", EXPORT, "--cache")
    second = copy_repo(tmp_path_factory.mktemp("second"))
    make_offline(second)
    b = cached_run(second, cache, "all", EXPORT, "--cache")
    print(f"\nsmoke DAG with --cache: first clone {a.seconds:.1f} s, second {b.seconds:.1f} s "
          f"({b.seconds / a.seconds:.2f} of the first)")
    return a, b, cache


def in_cache(path: Path, cache: Path) -> bool:
    """Whether `path` is a link into the cache folder `cache`."""
    return path.is_symlink() and Path(os.readlink(path)).is_relative_to(cache)


@pytest.mark.slow
def test_a_second_clone_takes_the_cached_jobs_from_the_cache_and_makes_the_same_tables(clones):
    a, b, cache = clones
    for provenance, log in CACHED_JOBS.items():
        # The first clone ran each job and moved its outputs into the cache.
        assert in_cache(a.repo / provenance, cache), provenance
        assert (a.repo / log).stat().st_size > 0, log
        assert f"Moving output file {provenance} to cache." in a.output
        # The second took them from there: links into the cache folder, no job run (Snakemake's
        # empty log), the same entry as the first's.
        assert in_cache(b.repo / provenance, cache), provenance
        assert f"Symlinking output file {provenance} from cache." in b.output
        assert (b.repo / log).stat().st_size == 0, f"{log} was written: the job ran"
        assert os.readlink(b.repo / provenance) == os.readlink(a.repo / provenance)
    assert "Moving output file" not in b.output
    # The dataset's folders: a link to the cache's in the first, a folder of links in the second.
    assert in_cache(a.repo / "results/dataset/images", cache)
    assert all(in_cache(p, cache) for p in (b.repo / "results/dataset/images").iterdir()
               if p.name != ".snakemake_timestamp")
    # The tables, not their jobs' provenance (whose wall times differ).
    tables = sorted(p.name for p in (a.repo / "results/tables").iterdir()
                    if not p.name.endswith(".provenance.json"))
    assert {"metrics.csv", "summary.csv", "summary.md", "claims.csv", "matched.csv"} <= set(tables)
    match, mismatch, errors = filecmp.cmpfiles(a.repo / "results/tables",
                                               b.repo / "results/tables", tables, shallow=False)
    assert (mismatch, errors) == ([], []), "the second clone's tables differ from the first's"
    # The report's cost table: the first clone timed its trainings by their provenance, the
    # second took both from the cache.
    report_a = (a.repo / "results/report/reproduction.md").read_text()
    report_b = (b.repo / "results/report/reproduction.md").read_text()
    assert "| train_td3 | 2 |" in report_a and "from the cache)" not in report_a
    assert "| train_td3 (2 from the cache) | 2 | 0.00 | 0.00 | - | - |" in report_b
    assert "the 2 taken from the cache" in " ".join(report_b.split())
    # Nothing left to do with the cache on; the benchmark files of the cached rules never made.
    again = cached_run(b.repo, cache, "all", EXPORT, "-n", "--cache", timeout=120)
    assert "Nothing to be done" in again.output
    assert not (b.repo / "results/benchmarks/train_td3").exists()
    shutil.rmtree(a.repo / "results")  # the cache entries stay: the second clone's links hold
    assert (b.repo / "results/controller/td3/seed0/model.zip").stat().st_size > 0
