# Closed-loop evaluation: one rollout per trajectory x controller x seed, then its metrics.


rule rollout:
    """Fly one closed-loop rollout: one trajectory, controller and seed."""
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
        config=declared_config("rollout"),
        perception=CFG.perception,
    script:
        "../scripts/rollout.py"


rule metrics:
    """The seven metrics of one rollout: Xdif, Ydif, Zdif, JvX, JvY, JrmsX, JrmsY."""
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
    params:
        config=declared_config("metrics"),
    script:
        "../scripts/metrics.py"


# A family's front on each axis (src/vtd3/analysis/front.py): one job per member, flown on every
# evaluation trajectory with the study's perception at the first seed. PD's (pd_front) is in rule
# all; a PI's (pi_front) is the same rules on its own family, built for results/tables/pi_vs_pd.md
# and for controller pi_tuned (rule tune_pi).
rule pd_front_point:
    """Fly one PD of PD's front family on every evaluation trajectory."""
    input:
        unpack(perception_inputs),
    output:
        json=f"{RESULTS}/{{family}}/point{{point}}.json",
    log:
        f"{RESULTS}/logs/{{family}}/point{{point}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{family}}/point{{point}}.tsv"
    wildcard_constraints:
        family=PD_FRONT.section,
        point=r"\d+",
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=front_point_runtime,
        gpu=lambda wildcards: gpu_ask([FAMILIES[wildcards.family].controller], CFG.perception),
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("pd_front_point"),
        perception=CFG.perception,
        trajectories=TRAJECTORIES,
        seed=FRONT_SEED,
    script:
        "../scripts/front_point.py"


use rule pd_front_point as pi_front_point with:
    """Fly one PI of PI's front family on every evaluation trajectory."""
    wildcard_constraints:
        family=PI_FRONT.section,
        point=r"\d+",


rule pd_front:
    """PD's accuracy-smoothness front per axis and trajectory: tables/front.csv."""
    input:
        points=front_points(PD_FRONT),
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
    params:
        config=declared_config("pd_front"),
    script:
        "../scripts/front_table.py"


use rule pd_front as pi_front with:
    """PI's accuracy-smoothness front per axis and trajectory: tables/pi_front.csv."""
    input:
        points=front_points(PI_FRONT),
    output:
        csv=f"{RESULTS}/tables/pi_front.csv",
    log:
        f"{RESULTS}/logs/pi_front/front.log",
    benchmark:
        f"{RESULTS}/benchmarks/pi_front/front.tsv"


# Controller pi_tuned's gains (src/vtd3/analysis/pi_vs_pd.py, pick_pi_gains): per axis, the member
# of PI's family of highest mean accuracy at equal smoothness against PD's front over the
# evaluation trajectories, among those defined on every one. Here, not in controller.smk, since it
# reads the fronts, whose rules this file defines.
rule tune_pi:
    """Pick controller pi_tuned's gains from PI's front against PD's."""
    input:
        front=rules.pd_front.output.csv,
        pi_front=rules.pi_front.output.csv,
    output:
        gains=f"{RESULTS}/controller/pi_tuned/gains.json",
        provenance=f"{RESULTS}/controller/pi_tuned/provenance.json",
    log:
        f"{RESULTS}/logs/tune_pi/tune_pi.log",
    benchmark:
        f"{RESULTS}/benchmarks/tune_pi/tune_pi.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("tune_pi"),
    script:
        "../scripts/tune_pi.py"
