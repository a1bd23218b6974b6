"""Snakemake job: Fig. 11, the car's trajectories with the walls -> results/figures/"""

from vtd3.analysis.figures.comparison import fig11_trajectories
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw):
        fig11_trajectories([cfg.trajectories[t] for t in cfg.evaluate], cfg.vehicle,
                           cfg.drone.start[:2], sm.output.png)
