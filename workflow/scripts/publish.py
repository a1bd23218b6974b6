"""Snakemake job: the study's run, copied to the same paths below paper/results/ (the report, its
figures and tables, and the small files they are drawn from)"""

from vtd3.analysis.publish import publish
from vtd3.jobs import job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    stale = publish(sm.input.files, sm.params.results, sm.params.published)
    log.info("published %d files under %s", len(sm.input.files), sm.params.published)
    for path in stale:
        log.info("removed %s: not among this run's files", path)
