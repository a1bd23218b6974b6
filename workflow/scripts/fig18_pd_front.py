"""Snakemake job: Fig. 18 (ours), PD's accuracy-smoothness front with the hand and tuned PD and
each TD3 seed -> results/figures/fig18_pd_front.png and .pdf"""

from vtd3.analysis.figures.comparison import fig18_pd_front
from vtd3.analysis.pd_search import front_table, mark_table
from vtd3.analysis.tables import Run, read_metrics
from vtd3.config import load_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = load_config(sm.config)
    with Provenance(sm.output.provenance, cfg.raw, grid=cfg.pd_front.grid):
        grid = front_table(sm.input.points)
        runs = [Run(t, c, int(s)) for t, c, s in sm.params.runs]
        marks = mark_table(read_metrics(list(zip(runs, sm.input.metrics, strict=True))))
        fig18_pd_front(grid, marks, sm.output.png, sm.output.pdf)
    log.info("grid:\n%s\nmarks:\n%s", grid.to_string(), marks.to_string())
