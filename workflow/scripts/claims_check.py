"""Snakemake job: the verdict on each claim of the paper -> results/tables/claims.csv"""

import pandas as pd

from vtd3.claims import claims_table, evaluate_claims, load_claims
from vtd3.config import load_config
from vtd3.jobs import Provenance, atomic_path, job_log
from vtd3.tables import improvements

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = load_config(sm.config)
    with Provenance(sm.output.provenance, cfg.raw):
        results = evaluate_claims(load_claims(sm.input.claims),
                                  improvements(pd.read_csv(sm.input.summary_csv)),
                                  sm.params.tolerance_pp)
        with atomic_path(sm.output.csv) as tmp:
            claims_table(results).to_csv(tmp, index=False)
    for r in results:
        log.info("%s: %s", r.claim.id, r.verdict)
