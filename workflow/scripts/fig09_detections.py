"""Snakemake job: paper Fig. 9, detections on validation images -> results/figures/fig09_*"""

from pathlib import Path

import pandas as pd

from vtd3.analysis.figures.perception import fig09_detections
from vtd3.config import job_config
from vtd3.device import torch_device, use_cores
from vtd3.jobs import job_log
from vtd3.perception.detector import load_detector, set_threads

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    device = torch_device(cfg.device)
    model = load_detector(sm.input.weights)
    model.add_callback("on_predict_start", set_threads(sm.threads))
    use_cores(sm.threads)
    fig09_detections(model, pd.read_csv(sm.input.index), Path(sm.input.index).parent,
                     cfg.detector.imgsz, sm.output.png, sm.output.pdf, device=device)
