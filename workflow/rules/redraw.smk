# Redraw a figure or table of the published run from paper/results/ alone, in seconds and without
# flying anything: `snakemake --cores 1 results/redraw/figures/fig14_square.png`, or every one the
# published files allow with `snakemake --cores 1 redraw`. Each rule below is the study's own
# (its script, params and config) with its inputs read from paper/results/ and everything it
# writes, logs and benchmarks included, under results/redraw/; paper/results/ is no rule's
# output (rule publish declares none), so a redraw plans its own job alone. Figs. 7 and 9 are not
# redrawn: they read the dataset's images and the detector's weights, which are not published;
# nor is the report, which reads every job's provenance and benchmark. The config is the
# study's, config/config.yaml, as the published run's is (rule publish). Include after every
# stage: the rules reused are theirs.
include: "redraw_common.smk"


use rule fig08_detector_training as redraw_fig08_detector_training with:
    """Redraw Fig. 8 from paper/results/ under results/redraw/."""
    input:
        results_csv=published(rules.fig08_detector_training.input.results_csv),
    output:
        **redrawn_outputs(rules.fig08_detector_training),
    log:
        redrawn(rules.fig08_detector_training.log[0]),
    benchmark:
        redrawn(rules.fig08_detector_training.benchmark)


use rule fig10_td3_training as redraw_fig10_td3_training with:
    """Redraw Fig. 10 of td3 from paper/results/ under results/redraw/."""
    input:
        training_csv=[published(p) for p in rules.fig10_td3_training.input.training_csv],
    output:
        **redrawn_outputs(rules.fig10_td3_training),
    log:
        redrawn(rules.fig10_td3_training.log[0]),
    benchmark:
        redrawn(rules.fig10_td3_training.benchmark)


use rule fig10_td3_paper_training as redraw_fig10_td3_paper_training with:
    """Redraw Fig. 10 of td3_paper from paper/results/ under results/redraw/."""
    input:
        training_csv=[published(p) for p in rules.fig10_td3_paper_training.input.training_csv],
    output:
        **redrawn_outputs(rules.fig10_td3_paper_training),
    log:
        redrawn(rules.fig10_td3_paper_training.log[0]),
    benchmark:
        redrawn(rules.fig10_td3_paper_training.benchmark)


use rule fig11_trajectories as redraw_fig11_trajectories with:
    """Redraw Fig. 11 for the published run's config under results/redraw/."""
    output:
        **redrawn_outputs(rules.fig11_trajectories),
    log:
        redrawn(rules.fig11_trajectories.log[0]),
    benchmark:
        redrawn(rules.fig11_trajectories.benchmark)


use rule fig12_tracking as redraw_fig12_tracking with:
    """Redraw Fig. 12 from paper/results/ under results/redraw/."""
    input:
        rollouts=[published(p) for p in rules.fig12_tracking.input.rollouts],
    output:
        **redrawn_outputs(rules.fig12_tracking),
    log:
        redrawn(rules.fig12_tracking.log[0]),
    benchmark:
        redrawn(rules.fig12_tracking.benchmark)


use rule fig_bars as redraw_fig_bars with:
    """Redraw one of Figs. 13 to 16 from paper/results/ under results/redraw/."""
    input:
        metrics=lambda wildcards: [published(p) for p in bar_metrics(wildcards)],
    output:
        **redrawn_outputs(rules.fig_bars),
    log:
        redrawn(rules.fig_bars.log[0]),
    benchmark:
        redrawn(rules.fig_bars.benchmark)


use rule fig17_policy_map as redraw_fig17_policy_map with:
    """Redraw Fig. 17 of td3 from paper/results/ under results/redraw/."""
    input:
        models=[published(p) for p in rules.fig17_policy_map.input.models],
    output:
        **redrawn_outputs(rules.fig17_policy_map),
    log:
        redrawn(rules.fig17_policy_map.log[0]),
    benchmark:
        redrawn(rules.fig17_policy_map.benchmark)


use rule fig17_td3_paper_policy_map as redraw_fig17_td3_paper_policy_map with:
    """Redraw Fig. 17 of td3_paper from paper/results/ under results/redraw/."""
    input:
        models=[published(p) for p in rules.fig17_td3_paper_policy_map.input.models],
    output:
        **redrawn_outputs(rules.fig17_td3_paper_policy_map),
    log:
        redrawn(rules.fig17_td3_paper_policy_map.log[0]),
    benchmark:
        redrawn(rules.fig17_td3_paper_policy_map.benchmark)


use rule fig18_pd_front as redraw_fig18_pd_front with:
    """Redraw Fig. 18 from paper/results/ under results/redraw/."""
    input:
        front=published(rules.fig18_pd_front.input.front),
        metrics_csv=published(rules.fig18_pd_front.input.metrics_csv),
    output:
        **redrawn_outputs(rules.fig18_pd_front),
    log:
        redrawn(rules.fig18_pd_front.log[0]),
    benchmark:
        redrawn(rules.fig18_pd_front.benchmark)


use rule matched as redraw_matched with:
    """Redraw tables/matched.md from paper/results/ under results/redraw/."""
    input:
        front=published(rules.matched.input.front),
        metrics_csv=published(rules.matched.input.metrics_csv),
    output:
        **redrawn_outputs(rules.matched),
    log:
        redrawn(rules.matched.log[0]),
    benchmark:
        redrawn(rules.matched.benchmark)


use rule tables as redraw_tables with:
    """Redraw the tables from paper/results/ under results/redraw/."""
    input:
        metrics=[published(p) for p in rules.tables.input.metrics],
        claims=rules.tables.input.claims,
    output:
        **redrawn_outputs(rules.tables),
    log:
        redrawn(rules.tables.log[0]),
    benchmark:
        redrawn(rules.tables.benchmark)


use rule claims_check as redraw_claims_check with:
    """Redraw tables/claims.csv from paper/results/ under results/redraw/."""
    input:
        metrics_csv=published(rules.claims_check.input.metrics_csv),
        front=published(rules.claims_check.input.front),
        claims=rules.claims_check.input.claims,
    output:
        **redrawn_outputs(rules.claims_check),
    log:
        redrawn(rules.claims_check.log[0]),
    benchmark:
        redrawn(rules.claims_check.benchmark)


use rule ablation_perception as redraw_ablation_perception with:
    """Redraw the perception ablation's table from paper/results/ under results/redraw/."""
    input:
        metrics=[published(p) for p in rules.ablation_perception.input.metrics],
    output:
        **redrawn_outputs(rules.ablation_perception),
    log:
        redrawn(rules.ablation_perception.log[0]),
    benchmark:
        redrawn(rules.ablation_perception.benchmark)


rule redraw:
    """Redraw every figure and table the published files allow, under results/redraw/."""
    input:
        redrawable,
