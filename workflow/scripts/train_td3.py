"""Snakemake job: TD3 trained with one seed -> results/controller/td3/seed{seed}/ (model.zip,
training.csv)"""

from vtd3.config import load_config
from vtd3.jobs import Provenance, job_log
from vtd3.loop.evaluation import make_training_perception, training_box_noise
from vtd3.perception.projected import state_noise_std
from vtd3.rl.training import train_td3

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = load_config(sm.config)
    seed = int(sm.wildcards.seed)
    with Provenance(sm.output.provenance, cfg.raw, seed, perception=sm.params.perception,
                    box=cfg.env.box, steps=cfg.td3.total_steps):
        noise = training_box_noise(cfg, sm.input)
        training = train_td3(cfg, make_training_perception(cfg, sm.input, seed), seed,
                             threads=sm.threads,
                             caps_sigma=None if noise is None else state_noise_std(cfg, noise))
        training.save(sm.output.model, sm.output.training_csv)
    log.info("%s", training.summary())
