"""Snakemake job: the seven metrics of one rollout and its command diagnostics
-> results/metrics/.../seed{seed}.json"""

import pandas as pd

from vtd3.config import load_config
from vtd3.jobs import job_log, write_json
from vtd3.metrics import command_diagnostics, tracking_metrics

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = load_config(sm.config)
    log_table = pd.read_csv(sm.input.log_csv)
    values = {**tracking_metrics(log_table, cfg.sim.desired_distance, cfg.px4.altitude_sp),
              **command_diagnostics(log_table, cfg.physics_steps_per_control
                                    // cfg.physics_steps_per_log)}
    write_json(sm.output.json, values)
    log.info("%s", values)
