# Helpers of workflow/rules/video.smk: the videos' inputs, report subcategory and targets.
VIDEO_SEED = SEEDS[0]
# PD, then each configured TD3 (the study's, then the paper's), side by side.
COMPARED = ["pd", *(c for c in TD3_CONTROLLERS if c in CONTROLLERS)]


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
    """The rollouts of PD and each TD3 on one trajectory and seed, each TD3's policy
    ({controller}_model) and the perception."""
    inputs = dict(perception_inputs(wildcards))
    for controller in COMPARED[1:]:
        inputs[f"{controller}_model"] = (
            f"{RESULTS}/controller/{controller}/seed{wildcards.seed}/model.zip"
        )
    for controller in COMPARED:
        inputs[f"{controller}_log"] = rules.rollout.output.log_csv.format(
            trajectory=wildcards.trajectory, controller=controller, seed=wildcards.seed
        )
    return inputs


def video_subcategory(wildcards):
    return trajectory_subcategory(wildcards.trajectory)


def comparison_videos():
    """The side-by-side videos the all target builds, where PD and the study's TD3 are
    configured."""
    if not {"pd", "td3"} <= set(CONTROLLERS):
        return []
    shown = TRAJECTORIES if CFG.report.videos is None else CFG.report.videos
    return expand(rules.comparison_video.output.mp4, trajectory=shown, seed=VIDEO_SEED)
