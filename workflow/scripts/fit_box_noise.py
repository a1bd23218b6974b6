"""Snakemake job: the detector's box error on the full-view validation images, and the noise
model the training fast path draws from -> results/detector/box_noise.json, box_errors.csv"""

from pathlib import Path

import pandas as pd

from vtd3.config import job_config
from vtd3.device import torch_device, use_cores
from vtd3.jobs import Provenance, atomic_path, job_log
from vtd3.perception.box_noise import detect_validation, fit_box_noise

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    device = torch_device(cfg.device)
    use_cores(sm.threads)
    with Provenance(sm.output.provenance, cfg.raw, device=device):
        errors = detect_validation(sm.input.weights, pd.read_csv(sm.input.index),
                                   Path(sm.input.index).parent, cfg.detector.imgsz,
                                   cfg.tracker.track_low_thresh, device, sm.threads)
        model = fit_box_noise(errors)
        with atomic_path(sm.output.errors) as tmp:
            errors.to_csv(tmp, index=False)
        model.save(sm.output.json)
    log.info("box noise from %d of %d cars: %s", model.samples, len(errors), model)
