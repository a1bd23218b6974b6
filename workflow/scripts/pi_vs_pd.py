"""Snakemake job: PI's front against PD's at equal smoothness and at equal accuracy
-> results/tables/pi_vs_pd.csv and pi_vs_pd.md"""

from vtd3.analysis.front import PI_FRONT, read_front_table
from vtd3.analysis.pi_vs_pd import write_pi_vs_pd
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw):
        table = write_pi_vs_pd(read_front_table(sm.input.front),
                               read_front_table(sm.input.pi_front, PI_FRONT), sm.output.csv,
                               sm.output.md)
    log.info("\n%s", table.to_string())
