"""Snakemake job: paper Fig. 10, TD3's training reward per seed -> results/figures/fig10_*"""

import pandas as pd

from vtd3.control.plots import fig10_td3_training
from vtd3.jobs import job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    paths = zip(sm.params.seeds, sm.input.training_csv, strict=True)
    fig10_td3_training({int(seed): pd.read_csv(path) for seed, path in paths},
                       sm.output.png, sm.output.pdf)
