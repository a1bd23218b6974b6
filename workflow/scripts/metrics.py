"""Snakemake job: the seven metrics of one rollout, the car's own smoothness beside them and
the command diagnostics -> results/metrics/.../seed{seed}.json"""

from vtd3.analysis.metrics import (
    car_smoothness,
    command_diagnostics,
    read_rollout_log,
    rollout_rows,
    tracking_metrics,
)
from vtd3.config import job_config
from vtd3.jobs import job_log, write_json
from vtd3.sim.trajectories import CarPath

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    rows_per_step = cfg.physics_steps_per_control // cfg.physics_steps_per_log
    path = CarPath(cfg.trajectories[sm.wildcards.trajectory], cfg.vehicle)
    # A log cut short (or damaged) is refused here, with its file named, not averaged.
    log_table = read_rollout_log(sm.input.log_csv, rollout_rows(
        path.duration, cfg.sim.end_hold_s, cfg.sim.control_period_s, rows_per_step))
    values = {**tracking_metrics(log_table, cfg.sim.desired_distance, cfg.px4.altitude_sp),
              **car_smoothness(log_table), **command_diagnostics(log_table, rows_per_step)}
    write_json(sm.output.json, values)
    log.info("%s", values)
