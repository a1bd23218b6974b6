"""Snakemake job: a family's front on each axis from its point files (the points say which
family) -> results/tables/front.csv (PD's) or pi_front.csv (a PI's)"""

from vtd3.analysis.front import front_table
from vtd3.jobs import atomic_path, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    table = front_table(sm.input.points)
    with atomic_path(sm.output.csv) as tmp:
        table.to_csv(tmp, index=False)
    log.info("%d points, %d on a front:\n%s", table["point"].nunique(),
             int(table["on_front"].sum()), table.to_string())
