"""Snakemake job: TD3 controller {td3} (td3, or td3_paper with the paper's recipe) trained with
one seed -> results/controller/{td3}/seed{seed}/ (model.zip, training.csv, and SB3's log of the
update rounds, progress.csv)"""

from vtd3.config import job_config, recipe_config
from vtd3.device import torch_device, use_cores
from vtd3.jobs import Provenance, job_log
from vtd3.loop.evaluation import make_training_perception, training_box_noise
from vtd3.perception.projected import state_noise_std
from vtd3.rl.training import train_td3

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = recipe_config(job_config(sm.config, sm.params.config, sm.rule), sm.wildcards.td3)
    seed = int(sm.wildcards.seed)
    device = torch_device(cfg.device)
    use_cores(sm.threads)
    with Provenance(sm.output.provenance, cfg.raw, seed, perception=sm.params.perception,
                    box=cfg.env.box, steps=cfg.td3.total_steps, device=device):
        noise = training_box_noise(cfg, sm.input)
        perception = make_training_perception(cfg, sm.input, seed, device, sm.threads)
        training = train_td3(cfg, perception, seed, threads=sm.threads,
                             caps_sigma=None if noise is None else state_noise_std(cfg, noise),
                             device=device)
        training.save(sm.output.model, sm.output.training_csv, sm.output.progress_csv)
    log.info("%s", training.summary())
