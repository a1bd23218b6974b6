"""Snakemake job: best.pt -> the detector.runtime's model and export_metrics.json (its val
metrics beside the torch model's, within detector export's tolerance). OpenVINO and ONNX Runtime
are CPU runtimes: the export and its validation run on the CPU whatever the config's device."""

import json
import logging
from pathlib import Path

import pandas as pd

from vtd3.config import job_config
from vtd3.device import use_cores
from vtd3.jobs import Provenance, job_log, write_json
from vtd3.perception.detector import import_ultralytics
from vtd3.perception.export import export_and_validate

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    import_ultralytics()  # configures its logger, which must then pass records on to the job log
    logging.getLogger("ultralytics").propagate = True
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    use_cores(sm.threads)
    det = cfg.detector
    with Provenance(sm.output.provenance, cfg.raw, det.seed):
        result = export_and_validate(
            sm.input.weights, sm.output.model, det.runtime, det.precision, det.imgsz,
            sm.threads, json.loads(Path(sm.input.metrics).read_text()),
            pd.read_csv(sm.input.index), Path(sm.input.data_yaml).parent)
        write_json(sm.output.metrics, result)
    log.info("%s %s export: val %s; difference to torch %s", det.runtime, det.precision,
             result["exported"]["overall"], result["difference"])
