"""Snakemake job: YOLOv8 from scratch -> results/detector/ (best.pt, results.csv, metrics.json)"""

import logging
from pathlib import Path

import pandas as pd

from vtd3.config import load_config
from vtd3.jobs import Provenance, job_log, write_json
from vtd3.perception.detector import evaluate_detector, import_ultralytics, train_detector

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    import_ultralytics()  # configures its logger, which must then pass records on to the job log
    logging.getLogger("ultralytics").propagate = True
    cfg = load_config(sm.config)
    det = cfg.detector
    dataset, index = Path(sm.input.data_yaml).parent, pd.read_csv(sm.input.index)
    with Provenance(sm.output.provenance, cfg.raw, det.seed):
        training = train_detector(det, dataset, index, Path(sm.output.weights).parents[1])
        metrics = evaluate_detector(sm.output.weights, index, dataset, det.imgsz, det.batch,
                                    det.threads)
        write_json(sm.output.metrics, {**metrics, "training": training})
    log.info("val: %s; training: %s", metrics["overall"], training)
