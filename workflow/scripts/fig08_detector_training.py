"""Snakemake job: paper Fig. 8, YOLOv8 losses and metrics per epoch -> results/figures/fig08_*"""

from vtd3.analysis.figures.perception import fig08_detector_training
from vtd3.jobs import job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    fig08_detector_training(sm.input.results_csv, sm.output.png, sm.output.pdf)
