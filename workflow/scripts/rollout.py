"""Snakemake job: one closed-loop rollout, a row every 0.1 s.

Output: results/rollouts/{trajectory}/{controller}/seed{seed}.csv
"""

from vtd3.config import load_config
from vtd3.evaluation import make_controller, make_perception
from vtd3.jobs import Provenance, atomic_path, job_log
from vtd3.rollout import run_rollout

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = load_config(sm.config)
    seed = int(sm.wildcards.seed)
    with Provenance(sm.output.provenance, cfg.raw, seed, trajectory=sm.wildcards.trajectory,
                    controller=sm.wildcards.controller, perception=sm.params.perception):
        controller = make_controller(cfg, sm.wildcards.controller, sm.input)
        table = run_rollout(cfg, sm.wildcards.trajectory, controller,
                            make_perception(cfg, sm.params.perception, sm.input), seed)
        with atomic_path(sm.output.log_csv) as tmp:
            table.to_csv(tmp, index=False)
    log.info("%d rows, detected in %.1f %% of them", len(table), 100 * table["detected"].mean())
