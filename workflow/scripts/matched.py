"""Snakemake job: each TD3 against PD's front at equal smoothness and at equal accuracy
-> results/tables/matched.csv and matched.md"""

from vtd3.analysis.front import read_front_table
from vtd3.analysis.intervals import from_report
from vtd3.analysis.matched import write_matched
from vtd3.analysis.tables import read_metrics_table
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw):
        matched = write_matched(read_front_table(sm.input.front),
                                read_metrics_table(sm.input.metrics_csv),
                                from_report(cfg.report), sm.output.csv, sm.output.md)
    log.info("\n%s", matched.to_string())
