"""Snakemake job: Fig. 17, each seed's command of a TD3 controller over (s1, s2)
-> results/figures/fig17_*"""

from vtd3.analysis.figures.policy_map import fig17_policy_map
from vtd3.config import job_config, recipe_config
from vtd3.control.td3 import residual_base
from vtd3.jobs import job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    cfg = recipe_config(job_config(sm.config, sm.params.config, sm.rule), sm.params.recipe)
    models = dict(zip((int(s) for s in sm.params.seeds), sm.input.models, strict=True))
    fig17_policy_map(models, cfg.td3, cfg.sim.max_speed, sm.output.png, sm.output.pdf,
                     residual_base(cfg), cfg.sim.control_period_s)
