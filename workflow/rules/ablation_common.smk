# Helpers of workflow/rules/ablation.smk: the ablation's perceptions, runs and inputs.
ABLATION_PERCEPTIONS = list(CFG.ablation_perceptions)
ABLATION = f"{RESULTS}/ablations/perception/{{perception}}"
# A run's log and benchmark file name.
ABLATION_RUN = "{perception}_{trajectory}_{controller}_seed{seed}"


wildcard_constraints:
    # Only the perceptions the study does not fly itself have runs under results/ablations/.
    perception="|".join(ABLATION_PERCEPTIONS[1:]),


def ablation_perception_inputs(wildcards):
    return perception_files(wildcards.perception)


def ablation_controller_inputs(wildcards):
    """controller_inputs, pd's log (which a pd_tuned run with the hand gains copies) being the
    ablation's own under the same perception, not the study's."""
    rollouts = f"{ABLATION}/rollouts".format(perception=wildcards.perception)
    return controller_inputs(wildcards, rollouts)


def ablation_runs():
    """(perception, trajectory, controller, seed) of every run of the table, the study's
    perception first, in the order of ablation_metrics_files()."""
    return [[p, t, c, s] for p in ABLATION_PERCEPTIONS for t in TRAJECTORIES
            for c in CONTROLLERS for s in SEEDS]


def ablation_metrics_files():
    """The metrics json of each run of ablation_runs(): the study's own under its perception."""
    return [
        (rules.metrics.output.json if p == CFG.perception else rules.ablation_metrics.output.json)
        .format(perception=p, trajectory=t, controller=c, seed=s)
        for p, t, c, s in ablation_runs()
    ]
