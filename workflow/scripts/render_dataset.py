"""Snakemake job: the rendered vehicle dataset -> results/dataset/ (images, labels, index, yaml)"""

from pathlib import Path

from vtd3.config import job_config
from vtd3.device import use_cores
from vtd3.jobs import Provenance, job_log
from vtd3.perception.dataset import render_dataset

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    use_cores(sm.threads)
    with Provenance(sm.output.provenance, cfg.raw, cfg.dataset.seed):
        index = render_dataset(cfg, Path(sm.output.data_yaml).parent)
    log.info("%d images: %s", len(index), index.groupby(["split", "scenario"]).size().to_dict())
