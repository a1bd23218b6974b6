"""Snakemake job: one point of Fig. 18, PD with the grid's gain set `point` on every
evaluation trajectory -> results/pd_front/point{point}.json"""

from vtd3.analysis.pd_search import front_grid, front_point
from vtd3.config import load_config
from vtd3.jobs import job_log, write_json
from vtd3.loop.evaluation import make_perception

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = load_config(sm.config)
    grid = front_grid(cfg)
    index = int(sm.wildcards.point)
    if index >= len(grid):
        raise ValueError(f"point {index} is not on the {cfg.pd_front.grid} x "
                         f"{cfg.pd_front.grid} grid of pd_front.grid (points 0 to {len(grid) - 1})")
    point = front_point(cfg, grid[index], list(sm.params.trajectories),
                        make_perception(cfg, sm.params.perception, sm.input, cfg.device,
                                        sm.threads), sm.params.seed)
    write_json(sm.output.json, point)
    log.info("%s", point)
