"""Snakemake job: one closed-loop rollout, a row every 0.1 s.

Output: results/rollouts/{trajectory}/{controller}/seed{seed}.csv

A pd_tuned rollout whose search kept the hand gains is pd's flight: it copies pd's log of the
same trajectory and seed (vtd3.loop.evaluation.hand_pd_log) and says so in its log and provenance.
"""

import shutil

from vtd3.config import job_config
from vtd3.device import use_cores
from vtd3.jobs import Provenance, atomic_path, job_log
from vtd3.loop.evaluation import hand_pd_log, make_controller, make_perception
from vtd3.loop.rollout import run_rollout

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    use_cores(sm.threads)
    seed = int(sm.wildcards.seed)
    name = sm.wildcards.controller
    copied = hand_pd_log(cfg, name, sm.input)
    with Provenance(sm.output.provenance, cfg.raw, seed, trajectory=sm.wildcards.trajectory,
                    controller=name, perception=sm.params.perception, copied_from=copied):
        if copied is not None:
            log.info("%s: the search kept the hand gains, so this is pd's flight; copying %s",
                     name, copied)
            with atomic_path(sm.output.log_csv) as tmp:
                shutil.copyfile(copied, tmp)
        else:
            controller = make_controller(cfg, name, sm.input, cfg.device)
            perception = make_perception(cfg, sm.params.perception, sm.input, cfg.device,
                                         sm.threads)
            table = run_rollout(cfg, sm.wildcards.trajectory, controller, perception, seed)
            with atomic_path(sm.output.log_csv) as tmp:
                table.to_csv(tmp, index=False)
            log.info("%d rows, detected in %.1f %% of them", len(table),
                     100 * table["detected"].mean())
