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
