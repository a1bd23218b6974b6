"""Snakemake job: controller pi_tuned's gains, the members of PI's family picked against PD's
front (vtd3.analysis.pi_vs_pd.pick_pi_gains).

Output: results/controller/pi_tuned/gains.json (the gains the pi_tuned rollouts read, and per
axis the member picked and its mean accuracy at equal smoothness) and provenance.json.
"""

from vtd3.analysis.front import PI_FRONT, read_front_table
from vtd3.analysis.pi_vs_pd import pick_pi_gains, write_pi_gains
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]) as log:
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    with Provenance(sm.output.provenance, cfg.raw):
        pick = pick_pi_gains(read_front_table(sm.input.front),
                             read_front_table(sm.input.pi_front, PI_FRONT))
        write_pi_gains(sm.output.gains, pick)
    for axis, member in pick.axes.items():
        log.info("%s axis: point %d, kp %g, ki %g, mean accuracy at equal smoothness %+.1f %%",
                 axis, member.point, member.kp, member.ki, member.accuracy_pct)
