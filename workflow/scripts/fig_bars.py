"""Snakemake job: Figs. 13-16, one trajectory's metrics per controller as grouped bars, drawn from
that trajectory's runs alone."""

from vtd3.analysis.figures.comparison import fig_bars
from vtd3.analysis.tables import Run, read_metrics
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw, trajectory=sm.params.trajectory):
        runs = [(Run(t, c, int(s)), path)
                for (t, c, s), path in zip(sm.params.runs, sm.input.metrics, strict=True)]
        fig_bars(sm.params.trajectory, read_metrics(runs), sm.output.png)
