# Helpers of workflow/rules/video.smk: the videos' inputs, report subcategory and targets.
VIDEO_SEED = SEEDS[0]
COMPARED = ["pd", "td3"]


def video_inputs(wildcards):
    """The rollout CSV to check the replay against, and what its controller and perception need."""
    return {
        **perception_inputs(wildcards),
        **controller_inputs(wildcards),
        f"{wildcards.controller}_log": rules.rollout.output.log_csv.format(
            trajectory=wildcards.trajectory, controller=wildcards.controller, seed=wildcards.seed
        ),
    }


def comparison_video_inputs(wildcards):
    """The PD and TD3 rollouts of one trajectory and seed, the TD3 policy and the perception."""
    inputs = dict(perception_inputs(wildcards))
    inputs["model"] = f"{RESULTS}/controller/td3/seed{wildcards.seed}/model.zip"
    for controller in COMPARED:
        inputs[f"{controller}_log"] = rules.rollout.output.log_csv.format(
            trajectory=wildcards.trajectory, controller=controller, seed=wildcards.seed
        )
    return inputs


def video_subcategory(wildcards):
    return trajectory_subcategory(wildcards.trajectory)


def comparison_videos():
    """The side-by-side videos the all target builds, where both controllers are configured."""
    if not set(COMPARED) <= set(CONTROLLERS):
        return []
    shown = TRAJECTORIES if CFG.report.videos is None else CFG.report.videos
    return expand(rules.comparison_video.output.mp4, trajectory=shown, seed=VIDEO_SEED)
