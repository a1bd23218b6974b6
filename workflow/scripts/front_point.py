"""Snakemake job: member `point` of the `family` family (pd_front, pi_front) flown on every
evaluation trajectory -> results/{family}/point{point}.json"""

from vtd3.analysis.front import FAMILIES, fly_point, front_family
from vtd3.config import job_config
from vtd3.jobs import job_log, write_json
from vtd3.loop.evaluation import make_perception

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    name = sm.wildcards.family
    family = front_family(cfg, FAMILIES[name])
    index = int(sm.wildcards.point)
    if index >= len(family):
        raise ValueError(f"point {index} is not a member of the {name} family of "
                         f"{len(family)} (points 0 to {len(family) - 1})")
    point = fly_point(cfg, family[index], list(sm.params.trajectories),
                      make_perception(cfg, sm.params.perception, sm.input, cfg.device,
                                      sm.threads), sm.params.seed)
    write_json(sm.output.json, point)
    log.info("%s", point)
