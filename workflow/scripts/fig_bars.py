"""Snakemake job: Figs. 13-16, one trajectory's metrics per controller as grouped bars."""

import pandas as pd

from vtd3.analysis.figures.comparison import fig_bars
from vtd3.config import load_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    cfg = load_config(sm.config)
    with Provenance(sm.output.provenance, cfg.raw, trajectory=sm.params.trajectory):
        fig_bars(sm.params.trajectory, pd.read_csv(sm.input.metrics_csv), sm.output.png)
