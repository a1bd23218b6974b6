"""Snakemake job: metrics.csv, summary.{csv,md}, improvement_range.csv and, where the config
holds out trajectories, generalisation.csv -> results/tables/"""

from pathlib import Path

from vtd3.analysis.claims import load_claims
from vtd3.analysis.intervals import from_report
from vtd3.analysis.tables import Run, TableFiles, write_tables
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw):
        runs = [(Run(t, c, int(s)), path)
                for (t, c, s), path in zip(sm.params.runs, sm.input.metrics, strict=True)]
        held = sm.output.get("generalisation_csv")  # only where the config holds some out
        files = TableFiles(*(Path(sm.output[k]) for k in
                             ("metrics_csv", "summary_csv", "summary_md", "range_csv")),
                           generalisation_csv=Path(held) if held else None)
        summary = write_tables(runs, load_claims(sm.input.claims), files,
                               from_report(cfg.report), sm.params.heldout)
    log.info("%d runs, %d summary rows", len(runs), len(summary))
