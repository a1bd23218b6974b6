"""Snakemake job: paper Fig. 9, detections on validation images -> results/figures/fig09_*"""

from pathlib import Path

import pandas as pd

from vtd3.analysis.figures.perception import fig09_detections
from vtd3.config import load_config
from vtd3.jobs import job_log
from vtd3.perception.detector import load_detector

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    cfg = load_config(sm.config)
    fig09_detections(load_detector(sm.input.weights), pd.read_csv(sm.input.index),
                     Path(sm.input.index).parent, cfg.detector.imgsz, sm.output.png,
                     sm.output.pdf)
