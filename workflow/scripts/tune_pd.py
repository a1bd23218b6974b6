"""Snakemake job: the PD gain search of controller pd_tuned.

Output: results/controller/pd_tuned/gains.json (the gains the pd_tuned rollouts read, the hand
gains and both scores on the tuning paths), trials.csv (every trial) and provenance.json.
"""

from vtd3.analysis.pd_search import tune_pd, write_gains
from vtd3.config import job_config
from vtd3.jobs import Provenance, atomic_path, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    search = cfg.pd_search
    with Provenance(sm.output.provenance, cfg.raw, search.seed, trials=search.trials,
                    paths=search.paths, perception=search.perception):
        result, paths = tune_pd(cfg, progress=True)
        with atomic_path(sm.output.trials) as tmp:
            result.trials.to_csv(tmp, index=False)
        write_gains(sm.output.gains, result, paths, search)
    log.info("hand %s: %s", result.hand, result.hand_score)
    log.info("tuned %s: %s (%d of %d trials feasible)", result.best, result.best_score,
             int(result.trials["feasible"].sum()), len(result.trials))
