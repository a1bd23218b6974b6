# TD3 trained as the paper trains it (Section 4.2): one training per TD3 controller and seed in the
# vision-in-the-loop environment (with the configured perception, or on the fast path's projected
# boxes with the detector's noise, env.box), td3 with the study's recipe and td3_paper with the
# paper's (src/vtd3/config/recipes.py); Fig. 10 of td3's training reward and Fig. 17 of its policy.

rule train_td3:
    """Train one TD3 controller, td3 or td3_paper, at one seed."""
    input:
        unpack(training_box_inputs),
    output:
        model=f"{RESULTS}/controller/{{td3}}/seed{{seed}}/model.zip",
        training_csv=f"{RESULTS}/controller/{{td3}}/seed{{seed}}/training.csv",
        # SB3's logger: each update round's actor and critic losses (src/vtd3/rl/training.py).
        progress_csv=f"{RESULTS}/controller/{{td3}}/seed{{seed}}/progress.csv",
        provenance=f"{RESULTS}/controller/{{td3}}/seed{{seed}}/provenance.json",
    log:
        f"{RESULTS}/logs/train_{{td3}}/seed{{seed}}.log",
    wildcard_constraints:
        td3="|".join(TD3_CONTROLLERS),
    cache: cached("train_td3")
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=td3_runtime,
        gpu=torch_gpu,
    # The trainings are the longest jobs after the detector: start them before the rollouts.
    priority: 10
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("train_td3"),
        perception=lambda wildcards: training_perception(wildcards.td3),
        **cache_params("train_td3"),
    script:
        "../scripts/train_td3.py"


benchmarked("train_td3", f"{RESULTS}/benchmarks/train_{{td3}}/seed{{seed}}.tsv")


rule fig10_td3_training:
    """Fig. 10: the study's TD3 training reward, every seed."""
    input:
        training_csv=expand(rules.train_td3.output.training_csv, td3="td3", seed=SEEDS),
    output:
        png=report(
            f"{RESULTS}/figures/fig10_td3_training.png",
            caption="../report/fig10_td3_training.rst",
            category=REPORT_TD3,
        ),
        pdf=f"{RESULTS}/figures/fig10_td3_training.pdf",
    log:
        f"{RESULTS}/logs/figures/fig10_td3_training.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig10_td3_training.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fig10_td3_training", recipe="td3"),
        seeds=SEEDS,
        recipe="td3",
        stages=td3_stages("td3"),
    script:
        "../scripts/fig10_td3_training.py"


# Figs. 10 and 17 of the paper's TD3 (td3_paper), drawn as td3's are.
use rule fig10_td3_training as fig10_td3_paper_training with:
    """Fig. 10 of td3_paper, the paper's TD3: its training reward, every seed."""
    input:
        training_csv=expand(rules.train_td3.output.training_csv, td3="td3_paper", seed=SEEDS),
    output:
        png=report(
            f"{RESULTS}/figures/fig10_td3_paper_training.png",
            caption="../report/fig10_td3_training.rst",
            category=REPORT_TD3,
        ),
        pdf=f"{RESULTS}/figures/fig10_td3_paper_training.pdf",
    log:
        f"{RESULTS}/logs/figures/fig10_td3_paper_training.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig10_td3_paper_training.tsv"
    params:
        config=declared_config("fig10_td3_training", recipe="td3_paper"),
        seeds=SEEDS,
        recipe="td3_paper",
        stages=td3_stages("td3_paper"),


rule fig17_policy_map:
    """Fig. 17, ours: each of the study's TD3 policies, its command over the state."""
    input:
        models=expand(rules.train_td3.output.model, td3="td3", seed=SEEDS),
    output:
        png=report(
            f"{RESULTS}/figures/fig17_policy_map.png",
            caption="../report/fig17_policy_map.rst",
            category=REPORT_TD3,
        ),
        pdf=f"{RESULTS}/figures/fig17_policy_map.pdf",
    log:
        f"{RESULTS}/logs/figures/fig17_policy_map.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig17_policy_map.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fig17_policy_map", recipe="td3"),
        seeds=SEEDS,
        recipe="td3",
    script:
        "../scripts/fig17_policy_map.py"


use rule fig17_policy_map as fig17_td3_paper_policy_map with:
    """Fig. 17 of td3_paper, the paper's TD3: each policy's command over the state."""
    input:
        models=expand(rules.train_td3.output.model, td3="td3_paper", seed=SEEDS),
    output:
        png=report(
            f"{RESULTS}/figures/fig17_td3_paper_policy_map.png",
            caption="../report/fig17_policy_map.rst",
            category=REPORT_TD3,
        ),
        pdf=f"{RESULTS}/figures/fig17_td3_paper_policy_map.pdf",
    log:
        f"{RESULTS}/logs/figures/fig17_td3_paper_policy_map.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig17_td3_paper_policy_map.tsv"
    params:
        config=declared_config("fig17_policy_map", recipe="td3_paper"),
        seeds=SEEDS,
        recipe="td3_paper",


# The PD gain search behind controller pd_tuned (src/vtd3/analysis/pd_search.py): TPE over (kp,
# kd) of each axis on seeded random tuning paths (no evaluated or held-out trajectory), Xdif +
# Ydif under the hand PD's jitter, with the cheap boxes of pd_search.perception (no detector).
rule tune_pd:
    """Search the gains of controller pd_tuned on random tuning paths."""
    output:
        gains=f"{RESULTS}/controller/pd_tuned/gains.json",
        trials=f"{RESULTS}/controller/pd_tuned/trials.csv",
        provenance=f"{RESULTS}/controller/pd_tuned/provenance.json",
    log:
        f"{RESULTS}/logs/tune_pd/tune_pd.log",
    benchmark:
        f"{RESULTS}/benchmarks/tune_pd/tune_pd.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=tune_pd_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("tune_pd"),
    script:
        "../scripts/tune_pd.py"
