"""Snakemake job: a rollout video, one run or several side by side, replayed and checked
against the rollout CSVs.

Output: results/videos/{trajectory}/{controller}/seed{seed}.mp4 or
results/videos/{trajectory}/pd_vs_td3_seed{seed}.mp4
"""

from pathlib import Path

from vtd3.config import job_config
from vtd3.device import use_cores
from vtd3.jobs import job_log
from vtd3.loop.video import rollout_video

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    use_cores(sm.threads)
    logs = {name: sm.input[f"{name}_log"] for name in sm.params.controllers}
    frames = rollout_video(cfg, sm.wildcards.trajectory, int(sm.wildcards.seed), logs,
                           sm.params.perception, sm.input, sm.output.mp4, sm.threads,
                           cfg.device)
    log.info("%d frames, %d bytes; the replays equal %s", frames,
             Path(sm.output.mp4).stat().st_size, ", ".join(logs.values()))
