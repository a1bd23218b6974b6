# The comparison written up (paper Section 4.3): tables, Figures 11 to 16, the claims check, the
# reproduction report, and the copy of the study's run under paper/results/. Include after the
# other stages: the report shows their figures and provenance where their rules exist.
include: "report_common.smk"


# The front page of the HTML report, `snakemake --report results/report.html`; the figures and
# tables it shows are flagged with report() in each stage's rules.
report: "../report/workflow.rst"


rule tables:
    """The tables: metrics, summary with paired bootstrap intervals, generalisation."""
    input:
        metrics=metrics_files(),
        claims="paper/claims.yaml",
    output:
        metrics_csv=report(
            f"{RESULTS}/tables/metrics.csv",
            caption="../report/metrics_csv.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        summary_csv=report(
            f"{RESULTS}/tables/summary.csv",
            caption="../report/summary_csv.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        summary_md=report(
            f"{RESULTS}/tables/summary.md",
            caption="../report/summary_md.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        range_csv=report(
            f"{RESULTS}/tables/improvement_range.csv",
            caption="../report/improvement_range_csv.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        **generalisation_output(),
        provenance=f"{RESULTS}/tables/tables.provenance.json",
    log:
        f"{RESULTS}/logs/report/tables.log",
    benchmark:
        f"{RESULTS}/benchmarks/report/tables.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("tables"),
        runs=metrics_runs(),
        heldout=HELDOUT,
    script:
        "../scripts/tables.py"


rule claims_check:
    """Check the paper's claims against the hand PD and PD's front: tables/claims.csv."""
    input:
        metrics_csv=rules.tables.output.metrics_csv,
        front=rules.pd_front.output.csv,
        claims="paper/claims.yaml",
    output:
        csv=report(
            f"{RESULTS}/tables/claims.csv",
            caption="../report/claims_csv.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        provenance=f"{RESULTS}/tables/claims.provenance.json",
    log:
        f"{RESULTS}/logs/report/claims_check.log",
    benchmark:
        f"{RESULTS}/benchmarks/report/claims_check.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("claims_check"),
    script:
        "../scripts/claims_check.py"


rule fig11_trajectories:
    """Fig. 11: the car's trajectories and their walls."""
    output:
        png=report(
            f"{RESULTS}/figures/fig11_trajectories.png",
            caption="../report/fig11_trajectories.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        pdf=f"{RESULTS}/figures/fig11_trajectories.pdf",
        provenance=f"{RESULTS}/figures/fig11_trajectories.provenance.json",
    log:
        f"{RESULTS}/logs/figures/fig11_trajectories.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig11_trajectories.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fig11_trajectories"),
    script:
        "../scripts/fig11_trajectories.py"


rule fig12_tracking:
    """Fig. 12: the drone's and the car's positions and velocities over time, first seed."""
    input:
        rollouts=expand(
            rules.rollout.output.log_csv,
            zip,
            trajectory=[r[0] for r in tracking_runs()],
            controller=[r[1] for r in tracking_runs()],
            seed=[TRACKING_SEED] * len(tracking_runs()),
        ),
    output:
        png=report(
            f"{RESULTS}/figures/fig12_tracking.png",
            caption="../report/fig12_tracking.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        pdf=f"{RESULTS}/figures/fig12_tracking.pdf",
        provenance=f"{RESULTS}/figures/fig12_tracking.provenance.json",
    log:
        f"{RESULTS}/logs/figures/fig12_tracking.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig12_tracking.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fig12_tracking"),
        runs=tracking_runs(),
        seed=TRACKING_SEED,
    script:
        "../scripts/fig12_tracking.py"


rule fig_bars:
    """Figs. 13 to 16: each controller's seven metrics on one trajectory; target fig14_square, ..."""
    input:
        metrics=bar_metrics,
    output:
        png=report(
            f"{RESULTS}/figures/{{bar_figure}}.png",
            caption="../report/fig_bars.rst",
            category=REPORT_COMPARISON,
            subcategory=bar_subcategory,
        ),
        pdf=f"{RESULTS}/figures/{{bar_figure}}.pdf",
        provenance=f"{RESULTS}/figures/{{bar_figure}}.provenance.json",
    log:
        f"{RESULTS}/logs/figures/{{bar_figure}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/{{bar_figure}}.tsv"
    wildcard_constraints:
        bar_figure="|".join(BAR_FIGURES),
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fig_bars"),
        trajectory=lambda wildcards: BAR_FIGURES[wildcards.bar_figure],
        runs=lambda wildcards: bar_runs(BAR_FIGURES[wildcards.bar_figure]),
    script:
        "../scripts/fig_bars.py"


rule report:
    """The reproduction report: report/reproduction.md."""
    input:
        unpack(training_inputs),
        unpack(job_cost_inputs),
        template="paper/report_template.md",
        departures="paper/departures.yaml",
        metrics_csv=rules.tables.output.metrics_csv,
        summary_csv=rules.tables.output.summary_csv,
        summary_md=rules.tables.output.summary_md,
        claims_csv=rules.claims_check.output.csv,
        figures=report_figures(),
        provenance=provenance_inputs(),
        **matched_input(),
        **built_optional_tables(),
    output:
        md=report(
            f"{RESULTS}/report/reproduction.md",
            caption="../report/reproduction.rst",
            category=REPORT_DOCUMENT,
        ),
        provenance=f"{RESULTS}/report/reproduction.provenance.json",
    log:
        f"{RESULTS}/logs/report/report.log",
    benchmark:
        f"{RESULTS}/benchmarks/report/report.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("report"),
        # The timeline's: what each job held (every other rule asks for one) of the run's cores.
        job_threads={"train_detector": CFG.detector.threads},
        cores=run_cores(),
        **report_cache_params(),
    script:
        "../scripts/report.py"


# `snakemake --cores 2 publish`, on purpose only (no target needs it): the study's run, copied
# under paper/results/, whose files of an earlier run go. Refused before any job runs where the
# config is not config/config.yaml as committed (src/vtd3/analysis/publish.py). No output files:
# each request copies again, and paper/results/ is no rule's output, so the redraw rules
# (redraw.smk) read it as it is. No benchmark either: Snakemake takes it for an output.
rule publish:
    """Copy the study's run under paper/results/; only a run of config/config.yaml as committed."""
    input:
        unpack(publish_inputs),
    log:
        f"{RESULTS}/logs/report/publish.log",
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("publish"),
        results=RESULTS,
        published=PUBLISHED,
    script:
        "../scripts/publish.py"


# Each TD3 against PD's front at equal smoothness and equal accuracy (src/vtd3/analysis/matched.py).
rule matched:
    """Each TD3 against PD's front at equal smoothness and equal accuracy: tables/matched.md."""
    input:
        front=rules.pd_front.output.csv,
        metrics_csv=rules.tables.output.metrics_csv,
    output:
        csv=report(
            f"{RESULTS}/tables/matched.csv",
            caption="../report/matched_csv.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        md=f"{RESULTS}/tables/matched.md",
        provenance=f"{RESULTS}/tables/matched.provenance.json",
    log:
        f"{RESULTS}/logs/report/matched.log",
    benchmark:
        f"{RESULTS}/benchmarks/report/matched.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("matched"),
    script:
        "../scripts/matched.py"


# PI's front against PD's at equal smoothness and equal accuracy (src/vtd3/analysis/pi_vs_pd.py):
# not in rule all, since PI's family adds its own rollouts to the study (config pi_front).
rule pi_vs_pd:
    """PI's front against PD's at equal smoothness and accuracy, not in all: tables/pi_vs_pd.md."""
    input:
        front=rules.pd_front.output.csv,
        pi_front=rules.pi_front.output.csv,
    output:
        csv=f"{RESULTS}/tables/pi_vs_pd.csv",
        md=f"{RESULTS}/tables/pi_vs_pd.md",
        provenance=f"{RESULTS}/tables/pi_vs_pd.provenance.json",
    log:
        f"{RESULTS}/logs/report/pi_vs_pd.log",
    benchmark:
        f"{RESULTS}/benchmarks/report/pi_vs_pd.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("pi_vs_pd"),
    script:
        "../scripts/pi_vs_pd.py"


rule fig18_pd_front:
    """Fig. 18, ours: PD's front per axis and trajectory, the hand PD and each TD3 on it."""
    input:
        front=rules.pd_front.output.csv,
        metrics_csv=rules.tables.output.metrics_csv,
    output:
        png=report(
            f"{RESULTS}/figures/fig18_pd_front.png",
            caption="../report/fig18_pd_front.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        pdf=f"{RESULTS}/figures/fig18_pd_front.pdf",
        provenance=f"{RESULTS}/figures/fig18_pd_front.provenance.json",
    log:
        f"{RESULTS}/logs/figures/fig18_pd_front.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig18_pd_front.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fig18_pd_front"),
    script:
        "../scripts/fig18_pd_front.py"
