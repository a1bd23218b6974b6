# Ablations: targets of their own, not in rule all. Include after evaluate.smk and report.smk:
# they reuse the rollout and metrics scripts and the study's runs, and the report's bootstrap.
#
# The perception ablation, `snakemake --cores 2 ablation_perception`: every controller on the
# evaluation trajectories and seeds under each perception of ablation.perceptions, and the table
# of what each does against the study's own perception (src/vtd3/analysis/ablation.py). The study's
# perception is not flown again: its runs are the study's own (rules rollout and metrics).
include: "ablation_common.smk"


rule ablation_rollout:
    """Fly one rollout of the perception ablation under another perception."""
    input:
        unpack(ablation_perception_inputs),
        unpack(ablation_controller_inputs),
    output:
        log_csv=f"{ABLATION}/rollouts/{{trajectory}}/{{controller}}/seed{{seed}}.csv",
        provenance=(
            f"{ABLATION}/rollouts/{{trajectory}}/{{controller}}/seed{{seed}}.provenance.json"
        ),
    log:
        f"{RESULTS}/logs/ablations/perception/rollout/{ABLATION_RUN}.log",
    benchmark:
        f"{RESULTS}/benchmarks/ablations/perception/rollout/{ABLATION_RUN}.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=ablation_rollout_runtime,
        gpu=ablation_rollout_gpu,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("ablation_rollout"),
        perception=lambda wildcards: wildcards.perception,
    script:
        "../scripts/rollout.py"


rule ablation_metrics:
    """The metrics of one rollout of the perception ablation."""
    input:
        log_csv=rules.ablation_rollout.output.log_csv,
    output:
        json=f"{ABLATION}/metrics/{{trajectory}}/{{controller}}/seed{{seed}}.json",
    log:
        f"{RESULTS}/logs/ablations/perception/metrics/{ABLATION_RUN}.log",
    benchmark:
        f"{RESULTS}/benchmarks/ablations/perception/metrics/{ABLATION_RUN}.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("ablation_metrics"),
    script:
        "../scripts/metrics.py"


rule ablation_perception:
    """The perception ablation, not in all: every controller under each perception."""
    input:
        metrics=ablation_metrics_files(),
    output:
        csv=report(
            f"{RESULTS}/tables/ablation_perception.csv",
            caption="../report/ablation_perception_csv.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
        md=OPTIONAL_TABLES["ablation_perception"],
        provenance=f"{RESULTS}/tables/ablation_perception.provenance.json",
    log:
        f"{RESULTS}/logs/report/ablation_perception.log",
    benchmark:
        f"{RESULTS}/benchmarks/report/ablation_perception.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("ablation_perception"),
        runs=ablation_runs(),
        perceptions=ABLATION_PERCEPTIONS,
        reference=CFG.perception,
    script:
        "../scripts/ablation_table.py"
