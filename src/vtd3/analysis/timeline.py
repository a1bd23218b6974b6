"""When a run's jobs ran and how many of its cores they left idle.

Snakemake writes a job's `benchmark:` file when the job ends, with its wall time `s`: the file's
modification time less `s` is when it started. Each job holds its rule's threads for that span
(the scheduler's view: a job asking for two cores keeps both whether it computes on both or not).
The run's idle core-minutes are the cores it was given times its span less what its jobs held:
what a better schedule could still fill.

A rule under Snakemake's between-workflow cache (`--cache`) has no benchmark file: Snakemake
refuses one, since a job taken from the cache has no time to record. Its jobs are timed by their
provenance.json instead (`wall_time_s`, written when the job's work ends). A job taken from the
cache ran nowhere in this run: its outputs are links into the cache folder and Snakemake left its
log empty (`from_cache`), and it is left out of the timeline.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd


@dataclass(frozen=True)
class Job:
    rule: str
    start: float  # epoch seconds
    end: float
    threads: int

    @property
    def seconds(self) -> float:
        return self.end - self.start


def jobs_from_benchmarks(benchmarks: Mapping[str, Sequence[str | os.PathLike[str]]],
                         threads: Mapping[str, int]) -> list[Job]:
    """One Job per benchmark file, by rule, holding `threads[rule]` cores (1 if not named)."""
    jobs = []
    for rule, paths in benchmarks.items():
        for path in paths:
            seconds = float(pd.read_csv(path, sep="\t")["s"].iloc[-1])
            end = Path(path).stat().st_mtime
            jobs.append(Job(rule, end - seconds, end, int(threads.get(rule, 1))))
    return sorted(jobs, key=lambda job: job.start)


def from_cache(provenance: str | os.PathLike[str], log: str | os.PathLike[str]) -> bool:
    """Whether Snakemake took the job of `provenance` (an output) and `log` from its
    between-workflow cache: the output is a link into the cache, and the job wrote no log
    (Snakemake leaves an empty one). A job that ran and was stored is a link too, with its log."""
    log = Path(log)
    return Path(provenance).is_symlink() and (not log.exists() or log.stat().st_size == 0)


def wall_time(provenance: str | os.PathLike[str]) -> float:
    """The seconds a job's work took, from its provenance.json."""
    return float(json.loads(Path(provenance).read_text())["wall_time_s"])


def jobs_from_provenance(records: Mapping[str, Sequence[tuple[str | os.PathLike[str],
                                                              str | os.PathLike[str]]]],
                         threads: Mapping[str, int]) -> list[Job]:
    """One Job per (provenance.json, log) of a cached rule's job, by rule, that ran here (not
    `from_cache`): it ended about when its provenance.json was last modified (Snakemake moves
    it into the cache right after the job), its wall time before; holding `threads[rule]`
    cores."""
    jobs = []
    for rule, pairs in records.items():
        for provenance, log in pairs:
            if from_cache(provenance, log):
                continue
            end = Path(provenance).stat().st_mtime
            jobs.append(Job(rule, end - wall_time(provenance), end, int(threads.get(rule, 1))))
    return sorted(jobs, key=lambda job: job.start)


def busy_cores(jobs: Sequence[Job], start: float, end: float) -> float:
    """The core-seconds `jobs` held between `start` and `end`."""
    return sum(job.threads * max(0.0, min(job.end, end) - max(job.start, start)) for job in jobs)


def idle_core_minutes(jobs: Sequence[Job], cores: int, start: float | None = None,
                      end: float | None = None) -> float:
    """Core-minutes of `cores` that no job held between `start` and `end` (by default the
    jobs' whole span). A job asking for more than `cores` is scaled down to them, as Snakemake
    does."""
    start = min(job.start for job in jobs) if start is None else start
    end = max(job.end for job in jobs) if end is None else end
    held = [Job(j.rule, j.start, j.end, min(j.threads, cores)) for j in jobs]
    return max(0.0, cores * (end - start) - busy_cores(held, start, end)) / 60


def summary(jobs: Sequence[Job], cores: int, first_minutes: float = 10.0) -> dict[str, float]:
    """The span (min), the core-minutes held and left idle, and the idle core-minutes of the
    span's first `first_minutes` minutes."""
    start, end = min(job.start for job in jobs), max(job.end for job in jobs)
    early = min(end, start + 60 * first_minutes)
    idle = idle_core_minutes(jobs, cores, start, end)
    return {"span_min": (end - start) / 60,
            "held_core_min": cores * (end - start) / 60 - idle,
            "idle_core_min": idle,
            "first_minutes": first_minutes,
            "idle_core_min_first": idle_core_minutes(jobs, cores, start, early)}
