"""Snakemake job: Fig. 12, one seed's rollouts of every trajectory and controller."""

import pandas as pd

from vtd3.analysis.figures.comparison import fig12_tracking
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw, sm.params.seed):
        rollouts: dict[str, dict[str, pd.DataFrame]] = {}
        for (trajectory, controller), path in zip(sm.params.runs, sm.input.rollouts, strict=True):
            rollouts.setdefault(trajectory, {})[controller] = pd.read_csv(path)
        fig12_tracking(rollouts, cfg.sim.desired_distance, cfg.px4.altitude_sp, sm.output.png)
