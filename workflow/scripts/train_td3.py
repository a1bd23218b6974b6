"""Snakemake job: TD3 trained with one seed -> results/controller/td3/seed{seed}/ (model.zip,
training.csv)"""

from vtd3.config import load_config
from vtd3.control.td3 import train_td3
from vtd3.evaluation import make_perception
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = load_config(sm.config)
    seed = int(sm.wildcards.seed)
    with Provenance(sm.output.provenance, cfg.raw, seed, perception=sm.params.perception,
                    steps=cfg.td3.total_steps):
        training = train_td3(cfg, make_perception(cfg, sm.params.perception, sm.input), seed,
                             threads=sm.threads)
        training.save(sm.output.model, sm.output.training_csv)
    log.info("%s", training.summary())
