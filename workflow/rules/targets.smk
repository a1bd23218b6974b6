# Each figure of the paper a target by its name: `snakemake --cores 2 fig14_square` builds
# results/figures/fig14_square.png and .pdf. A figure drawn by a rule of its own is named after
# its rule (fig07_dataset ... fig12_tracking, fig10_td3_paper_training, fig17_policy_map,
# fig18_pd_front, ...); the bar figures, one rule (fig_bars) for every evaluated trajectory, get
# a rule of each one's name here: fig13_triangular ... fig16_square_wave, and bars_NAME for a
# trajectory of one's own. Include after report.smk, which defines fig_bars and BAR_FIGURES.

for _bar_figure, _trajectory in BAR_FIGURES.items():

    rule:
        f"""The seven metrics on {_trajectory}: {RESULTS}/figures/{_bar_figure}.png and .pdf."""
        name:
            _bar_figure
        localrule: True
        input:
            png=expand(rules.fig_bars.output.png, bar_figure=_bar_figure),
            pdf=expand(rules.fig_bars.output.pdf, bar_figure=_bar_figure),
