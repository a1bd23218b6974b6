# Closed-loop evaluation: one rollout per trajectory x controller x seed, then its metrics.


rule rollout:
    input:
        unpack(perception_inputs),
        unpack(controller_inputs),
    output:
        log_csv=f"{RESULTS}/rollouts/{{trajectory}}/{{controller}}/seed{{seed}}.csv",
        provenance=f"{RESULTS}/rollouts/{{trajectory}}/{{controller}}/seed{{seed}}.provenance.json",
    log:
        f"{RESULTS}/logs/rollout/{{trajectory}}_{{controller}}_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/rollout/{{trajectory}}_{{controller}}_seed{{seed}}.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=rollout_runtime,
        gpu=rollout_gpu,
    conda:
        "../envs/vtd3.yaml"
    params:
        perception=CFG.perception,
    script:
        "../scripts/rollout.py"


rule metrics:
    input:
        log_csv=rules.rollout.output.log_csv,
    output:
        json=f"{RESULTS}/metrics/{{trajectory}}/{{controller}}/seed{{seed}}.json",
    log:
        f"{RESULTS}/logs/metrics/{{trajectory}}_{{controller}}_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/metrics/{{trajectory}}_{{controller}}_seed{{seed}}.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    script:
        "../scripts/metrics.py"


# PD's front on each axis (src/vtd3/analysis/front.py): one job per member of the pd_front family,
# flown on every evaluation trajectory with the study's perception at the first seed.
rule pd_front_point:
    input:
        unpack(perception_inputs),
    output:
        json=f"{RESULTS}/pd_front/point{{point}}.json",
    log:
        f"{RESULTS}/logs/pd_front/point{{point}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/pd_front/point{{point}}.tsv"
    wildcard_constraints:
        point=r"\d+",
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=pd_front_runtime,
        gpu=lambda wildcards: gpu_ask(["pd"], CFG.perception),
    conda:
        "../envs/vtd3.yaml"
    params:
        perception=CFG.perception,
        trajectories=TRAJECTORIES,
        seed=FRONT_SEED,
        # What a point depends on beyond its gains, so that Snakemake flies it again.
        settings={key: CFG.raw[key] for key in ("pd_front", "pd", "sim", "camera", "drone",
                                                "px4", "vehicle", "tracker")},
    script:
        "../scripts/pd_front_point.py"


rule pd_front:
    input:
        points=front_points(),
    output:
        csv=report(
            f"{RESULTS}/tables/front.csv",
            caption="../report/front_csv.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        ),
    log:
        f"{RESULTS}/logs/pd_front/front.log",
    benchmark:
        f"{RESULTS}/benchmarks/pd_front/front.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    script:
        "../scripts/pd_front.py"
