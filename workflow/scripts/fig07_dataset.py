"""Snakemake job: paper Fig. 7, the dataset's three scenarios -> results/figures/fig07_dataset"""

from pathlib import Path

import pandas as pd

from vtd3.analysis.figures.perception import fig07_dataset
from vtd3.jobs import job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    fig07_dataset(pd.read_csv(sm.input.index), Path(sm.input.index).parent, sm.output.png,
                  sm.output.pdf)
