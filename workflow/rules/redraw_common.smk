# Helpers of workflow/rules/redraw.smk: where a redrawn file goes, and what `redraw` draws.
REDRAWN = f"{RESULTS}/redraw"


def redrawn(path):
    """Where a redraw rule writes what the study's rule writes at `path` under results/."""
    return f"{REDRAWN}/{Path(path).relative_to(RESULTS).as_posix()}"


def redrawn_outputs(study_rule):
    return {name: redrawn(path) for name, path in study_rule.output.items()}


# The redraw rules, each with the output `redraw` asks for: its PNG, or its table.
REDRAW_RULES = {
    "redraw_fig08_detector_training": "png",
    "redraw_fig10_td3_training": "png",
    "redraw_fig10_td3_paper_training": "png",
    "redraw_fig11_trajectories": "png",
    "redraw_fig12_tracking": "png",
    "redraw_fig_bars": "png",
    "redraw_fig18_pd_front": "png",
    "redraw_tables": "summary_md",
    "redraw_claims_check": "csv",
    "redraw_fig17_policy_map": "png",
    "redraw_fig17_td3_paper_policy_map": "png",
    "redraw_matched": "md",
    "redraw_ablation_perception": "md",
}


def redrawable(wildcards):
    """What `redraw` draws: the target of each redraw rule whose published inputs all exist
    (the ablation's table only where its files were built and published)."""
    targets = []
    for name, key in REDRAW_RULES.items():
        redraw_rule = getattr(rules, name)
        if name == "redraw_fig_bars":  # one figure per trajectory, each from its own runs
            targets += [getattr(redraw_rule.output, key).format(bar_figure=figure)
                        for figure, trajectory in BAR_FIGURES.items()
                        if all(Path(published(f)).exists() for f in bar_metrics_of(trajectory))]
        elif all(Path(f).exists() for f in redraw_rule.input):
            targets.append(getattr(redraw_rule.output, key))
    return list(dict.fromkeys(targets))
