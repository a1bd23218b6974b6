"""The run's timeline from its benchmark files: when each job ran, what it held, what was idle."""

import os

import pytest

from vtd3.analysis import timeline

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def bench(tmp_path, name: str, start: float, seconds: float):
    path = tmp_path / f"{name}.tsv"
    path.write_text(HEADER + f"{seconds}\t0:00:00\t1\t0\t0\t0\t0\t0\t0\t1\n")
    os.utime(path, (start + seconds, start + seconds))
    return path


def test_a_job_started_its_wall_time_before_its_file_was_written(tmp_path):
    jobs = timeline.jobs_from_benchmarks({"rollout": [bench(tmp_path, "r", 5000.0, 42.0)]}, {})
    assert [(j.rule, j.start, j.end, j.threads) for j in jobs] == [("rollout", 5000.0, 5042.0, 1)]


def test_idle_core_minutes_count_what_no_job_held(tmp_path):
    """On 3 cores: a two-core detector training for 10 min with a one-core job beside it for
    its first 4 min, then two one-core jobs of 6 and 3 min."""
    files = {"train_detector": [bench(tmp_path, "d", 0.0, 600.0)],
             "tune_pd": [bench(tmp_path, "t", 0.0, 240.0)],
             "rollout": [bench(tmp_path, "r0", 600.0, 360.0), bench(tmp_path, "r1", 600.0, 180.0)]}
    jobs = timeline.jobs_from_benchmarks(files, {"train_detector": 2})
    # On 3 cores nothing is scaled: idle = 3 x 16 - (2 x 10 + 4 + 6 + 3) = 15.
    assert timeline.idle_core_minutes(jobs, cores=3) == pytest.approx(15.0)
    summary = timeline.summary(jobs, cores=3, first_minutes=10.0)
    assert summary["span_min"] == pytest.approx(16.0)
    assert summary["held_core_min"] == pytest.approx(33.0)
    # The first 10 min: 3 x 10 - (2 x 10 + 4) = 6.
    assert summary["idle_core_min_first"] == pytest.approx(6.0)
    # After the detector, the two jobs on 2 cores: 2 x 6 - (6 + 3).
    assert timeline.idle_core_minutes(jobs, cores=2, start=600.0) == pytest.approx(3.0)


def test_a_job_asking_for_more_cores_than_the_run_has_holds_them_all(tmp_path):
    jobs = timeline.jobs_from_benchmarks({"train_detector": [bench(tmp_path, "d", 0.0, 600.0)]},
                                         {"train_detector": 4})
    assert timeline.idle_core_minutes(jobs, cores=2) == pytest.approx(0.0)


def test_a_cached_job_taken_from_the_cache_is_told_by_its_link_and_empty_log(tmp_path):
    """Under --cache a job's outputs are links into the cache whether it ran (and was stored) or
    was taken from there; only a job that ran wrote its log (Snakemake leaves an empty one)."""
    entry = tmp_path / "entry_provenance.json"
    entry.write_text('{"wall_time_s": 42.0}')
    os.utime(entry, (1042.0, 1042.0))
    link = tmp_path / "provenance.json"
    link.symlink_to(entry)
    ran, taken = tmp_path / "ran.log", tmp_path / "taken.log"
    ran.write_text("trained\n")
    taken.write_text("")
    assert not timeline.from_cache(link, ran)
    assert timeline.from_cache(link, taken) and timeline.from_cache(link, tmp_path / "none.log")
    assert not timeline.from_cache(entry, taken)  # no link: the job ran without the cache
    jobs = timeline.jobs_from_provenance({"train_td3": [(link, ran), (link, taken)]}, {})
    assert [(j.rule, j.start, j.end, j.threads) for j in jobs] == [("train_td3", 1000.0, 1042.0,
                                                                     1)]
