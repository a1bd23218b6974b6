"""Snakemake job: YOLOv8 from scratch -> results/detector/ (best.pt, results.csv, metrics.json)"""

import logging
import os
from pathlib import Path

# Set before torch loads (libgomp reads it then): OpenMP threads waiting at a barrier sleep
# instead of spinning. On the 2-core machine shared with other jobs, a spinning thread steals the
# core its partner needs: a training epoch (416 px, 2 threads) took 339 s with GNU OpenMP's
# default spinning and 92 s with PASSIVE (benchmarks/bench_detector_threads.py). Inference is the
# other way round (many short parallel regions: 24 ms a frame on 2 spinning threads, 46 ms on 2
# sleeping ones), so only this training job sets it.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import pandas as pd  # noqa: E402

from vtd3.config import job_config  # noqa: E402
from vtd3.device import torch_device, use_cores  # noqa: E402
from vtd3.jobs import Provenance, job_log, write_json  # noqa: E402
from vtd3.perception.detector import (  # noqa: E402
    evaluate_detector,
    import_ultralytics,
    train_detector,
)

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    import_ultralytics()  # configures its logger, which must then pass records on to the job log
    logging.getLogger("ultralytics").propagate = True
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    device = torch_device(cfg.device)
    use_cores(sm.threads)
    det = cfg.detector
    dataset, index = Path(sm.input.data_yaml).parent, pd.read_csv(sm.input.index)
    with Provenance(sm.output.provenance, cfg.raw, det.seed, device=device):
        training = train_detector(det, dataset, index, Path(sm.output.weights).parents[1],
                                  threads=sm.threads, device=device)
        metrics = evaluate_detector(sm.output.weights, index, dataset, det.imgsz, det.batch,
                                    sm.threads, device=device)
        write_json(sm.output.metrics, {**metrics, "training": training})
    log.info("val: %s; training: %s", metrics["overall"], training)
