"""Snakemake job: copy the report, its figures and the tables under paper/results/"""

from vtd3.analysis.report import publish
from vtd3.jobs import job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    publish(list(zip(sm.input.files, sm.output.files, strict=True)))
    log.info("published %d files", len(sm.output.files))
