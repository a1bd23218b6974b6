"""Snakemake job: paper Fig. 10, a TD3 controller's training reward per seed
-> results/figures/fig10_*"""

from vtd3.analysis.figures.training import fig10_td3_training, read_training_log
from vtd3.config import job_config, recipe_config
from vtd3.jobs import job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    cfg = recipe_config(job_config(sm.config, sm.params.config, sm.rule), sm.params.recipe)
    steps = cfg.td3.total_steps
    paths = zip(sm.params.seeds, sm.input.training_csv, strict=True)
    # A training.csv cut short or damaged is refused with its name, not drawn.
    fig10_td3_training({int(seed): read_training_log(path, steps) for seed, path in paths},
                       sm.output.png, sm.output.pdf)
