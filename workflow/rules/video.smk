# Rollout videos: a rollout replayed with its seed, perception and controller, drawn per control
# step (src/vtd3/loop/video.py). Any single run is a target; `rule all` builds one PD | TD3 video per
# trajectory, of the first seed, which the HTML report embeds in the trajectory's subcategory.
include: "video_common.smk"


rule video:
    """Replay one rollout as a video: one trajectory, controller and seed."""
    input:
        unpack(video_inputs),
    output:
        mp4=f"{RESULTS}/videos/{{trajectory}}/{{controller}}/seed{{seed}}.mp4",
    log:
        f"{RESULTS}/logs/video/{{trajectory}}_{{controller}}_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/video/{{trajectory}}_{{controller}}_seed{{seed}}.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=lambda wildcards, attempt: video_runtime(wildcards, attempt, runs=1),
        gpu=rollout_gpu,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("video"),
        perception=CFG.perception,
        controllers=lambda wildcards: [wildcards.controller],
    script:
        "../scripts/video.py"


rule comparison_video:
    """PD, TD3 and the paper's TD3 side by side on one trajectory and seed."""
    input:
        unpack(comparison_video_inputs),
    output:
        mp4=report(
            f"{RESULTS}/videos/{{trajectory}}/pd_vs_td3_seed{{seed}}.mp4",
            caption="../report/comparison_video.rst",
            category=REPORT_COMPARISON,
            subcategory=video_subcategory,
        ),
    log:
        f"{RESULTS}/logs/video/{{trajectory}}_pd_vs_td3_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/video/{{trajectory}}_pd_vs_td3_seed{{seed}}.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=lambda wildcards, attempt: video_runtime(wildcards, attempt, runs=len(COMPARED)),
        gpu=lambda wildcards: gpu_ask(COMPARED, CFG.perception),
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("comparison_video", controllers=COMPARED),
        perception=CFG.perception,
        controllers=COMPARED,
        control_period_s=CFG.sim.control_period_s,
    script:
        "../scripts/video.py"
