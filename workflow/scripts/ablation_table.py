"""Snakemake job: the perception ablation's table -> results/tables/ablation_perception.{csv,md}"""

from pathlib import Path

from vtd3.analysis.ablation import write_ablation
from vtd3.analysis.intervals import from_report
from vtd3.analysis.tables import Run
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw):
        runs = [(p, Run(t, c, int(s)), path)
                for (p, t, c, s), path in zip(sm.params.runs, sm.input.metrics, strict=True)]
        table = write_ablation(runs, sm.params.reference, from_report(cfg.report),
                               Path(sm.output.csv), Path(sm.output.md))
    log.info("%d runs, %d rows", len(runs), len(table))
