"""Snakemake job: Fig. 18 (ours), PD's front on each axis and trajectory with the hand PD and
each TD3 seed -> results/figures/fig18_pd_front.png and .pdf"""

from vtd3.analysis.figures.front import fig18_pd_front
from vtd3.analysis.front import read_front_table
from vtd3.analysis.tables import read_metrics_table
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw):
        front = read_front_table(sm.input.front)
        fig18_pd_front(front, read_metrics_table(sm.input.metrics_csv), sm.output.png,
                       sm.output.pdf)
    log.info("front:\n%s", front[front["on_front"]].to_string())
