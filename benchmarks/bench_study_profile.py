"""Where a study's time went, per stage, for one or more runs side by side.

    python benchmarks/bench_study_profile.py --run base /work/base /tmp/base_time.txt \
        --run new /work/new /tmp/new_time.txt [--cores 2]

Each run is a label, the checkout it ran in (its results/benchmarks/ and its latest
.snakemake/log/*.snakemake.log, which says what each rule's jobs held when they asked for more
than one core) and optionally the `/usr/bin/time -v` output of its `snakemake --cores 2`. Per
stage (a folder of results/benchmarks/): the jobs, their summed wall time and the CPU time
Snakemake's sampler saw (a lower bound for jobs under a minute); then the run's wall time, its
jobs' span, the core-minutes they held and left idle (vtd3.analysis.timeline), and each later run
as a ratio of the first.
"""

from __future__ import annotations

import argparse
import re
from collections import defaultdict
from pathlib import Path

import pandas as pd

from vtd3.analysis import timeline

BLOCK = re.compile(r"^(?:local)?rule (\w+):\n((?:    .*\n)+)", re.MULTILINE)


def rule_threads(checkout: Path) -> dict[str, int]:
    """The cores each rule's jobs held, from the run's latest Snakemake log (Snakemake prints
    `threads:` for a job only where it asks for more than one)."""
    logs = sorted((checkout / ".snakemake" / "log").glob("*.snakemake.log"))
    if not logs:
        raise SystemExit(f"{checkout}: no .snakemake/log/*.snakemake.log; was the study run there?")
    threads: dict[str, int] = {}
    for rule, body in BLOCK.findall(logs[-1].read_text()):
        found = re.search(r"^    threads: (\d+)$", body, re.MULTILINE)
        threads[rule] = max(threads.get(rule, 1), int(found.group(1)) if found else 1)
    return threads


def wall_seconds(time_file: Path) -> float:
    """Elapsed wall time from `/usr/bin/time -v` output (h:mm:ss or m:ss.ss)."""
    text = time_file.read_text()
    found = re.search(r"Elapsed \(wall clock\) time.*: ([\d:.]+)", text)
    if found is None:
        raise SystemExit(f"{time_file}: no 'Elapsed (wall clock) time' line")
    seconds = 0.0
    for part in found.group(1).split(":"):
        seconds = 60 * seconds + float(part)
    return seconds


def profile(checkout: Path, time_file: Path | None, cores: int) -> dict[str, object]:
    root = checkout / "results" / "benchmarks"
    files = sorted(root.rglob("*.tsv"))
    if not files:
        raise SystemExit(f"{root}: no benchmark files")
    by_rule: dict[str, list[Path]] = defaultdict(list)
    stages: dict[str, dict[str, float]] = defaultdict(lambda: {"jobs": 0, "job": 0.0, "cpu": 0.0})
    threads = rule_threads(checkout)
    for path in files:
        stage = path.relative_to(root).parts[0]
        row = pd.read_csv(path, sep="\t").iloc[-1]
        stages[stage]["jobs"] += 1
        stages[stage]["job"] += float(row["s"]) / 60
        stages[stage]["cpu"] += float(pd.to_numeric(row["cpu_time"], errors="coerce") or 0) / 60
        # A folder is one rule's (rollout/) or holds one file per rule (detector/, figures/).
        by_rule[path.stem if path.stem in threads else stage].append(path)
    span = timeline.summary(timeline.jobs_from_benchmarks(by_rule, threads), cores)
    return {"stages": dict(stages), "span": span,
            "wall_min": wall_seconds(time_file) / 60 if time_file else None}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", nargs="+", action="append", required=True,
                        metavar=("LABEL CHECKOUT", "TIME_FILE"),
                        help="a run: its label, its checkout and optionally its /usr/bin/time -v "
                             "output")
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args()
    runs = {}
    for run in args.run:
        if len(run) not in (2, 3):
            parser.error(f"--run {' '.join(run)}: expected LABEL CHECKOUT [TIME_FILE]")
        runs[run[0]] = profile(Path(run[1]), Path(run[2]) if len(run) == 3 else None, args.cores)
    labels = list(runs)
    first = labels[0]
    stages = sorted({s for r in runs.values() for s in r["stages"]},
                    key=lambda s: -runs[first]["stages"].get(s, {"job": 0})["job"])
    print("\njob time per stage (min; CPU as Snakemake's sampler saw it)")
    print(f"  {'stage':12s}" + "".join(f" {lab + ' jobs':>10s} {lab + ' job':>10s} "
                                       f"{lab + ' CPU':>10s}" for lab in labels))
    for stage in stages:
        cells = ""
        for lab in labels:
            s = runs[lab]["stages"].get(stage, {"jobs": 0, "job": 0.0, "cpu": 0.0})
            cells += f" {s['jobs']:10d} {s['job']:10.2f} {s['cpu']:10.2f}"
        print(f"  {stage:12s}{cells}")
    print(f"\nthe run on {args.cores} cores (min)")
    rows = [("wall (/usr/bin/time)", lambda r: r["wall_min"]),
            ("jobs' span", lambda r: r["span"]["span_min"]),
            ("job time", lambda r: sum(s["job"] for s in r["stages"].values())),
            ("core-min held", lambda r: r["span"]["held_core_min"]),
            ("core-min idle", lambda r: r["span"]["idle_core_min"]),
            ("idle, first 10 min", lambda r: r["span"]["idle_core_min_first"])]
    print(f"  {'':22s}" + "".join(f" {lab:>10s}" for lab in labels)
          + "".join(f" {lab + '/' + first:>12s}" for lab in labels[1:]))
    for name, get in rows:
        values = [get(runs[lab]) for lab in labels]
        cells = "".join(f" {'-' if v is None else f'{v:.2f}':>10s}" for v in values)
        ratios = "".join(f" {'-' if not (v and values[0]) else f'{v / values[0]:.3f}':>12s}"
                         for v in values[1:])
        print(f"  {name:22s}{cells}{ratios}")


if __name__ == "__main__":
    main()
