"""Snakemake job: the verdict on each claim of the paper for each TD3 against each PD and against
PD's front, from the intervals of the paired improvement -> results/tables/claims.csv"""

from vtd3.analysis.claims import check_claims, claims_table, load_claims
from vtd3.analysis.front import read_front_table
from vtd3.analysis.intervals import from_report
from vtd3.analysis.tables import read_metrics_table
from vtd3.config import job_config
from vtd3.jobs import Provenance, atomic_path, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw):
        metrics = read_metrics_table(sm.input.metrics_csv)
        results = check_claims(load_claims(sm.input.claims), metrics, cfg.report.tolerance_pp,
                               from_report(cfg.report), read_front_table(sm.input.front))
        with atomic_path(sm.output.csv) as tmp:
            claims_table(results).to_csv(tmp, index=False)
    for (controller, baseline), claims in results.items():
        for r in claims:
            log.info("%s against %s, %s: %s", controller, baseline, r.claim.id, r.verdict)
