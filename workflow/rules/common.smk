# Shared helpers of the rules: target lists and wildcard constraints.
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(workflow.basedir) / "src"))
sys.path.insert(0, str(Path(workflow.basedir) / "workflow"))

from cache import cached_rules, code_fingerprint  # noqa: E402
from reads import job_slice  # noqa: E402

from vtd3.analysis.front import FAMILIES, PD_FRONT, PI_FRONT, front_family  # noqa: E402
from vtd3.config import TD3_CONTROLLERS, load_config, recipe_config  # noqa: E402
from vtd3.perception import DETECTOR_PERCEPTIONS  # noqa: E402
from vtd3.perception.export import model_path  # noqa: E402

# One typed, cross-checked view of the config (trajectory names, stage lengths, ...). The schema
# already ran in the Snakefile; this adds the checks a JSON Schema cannot express.
CFG = load_config(config)

# Where the run writes (config `results`): a second run beside the first in a folder of its own.
RESULTS = CFG.results
TRAJECTORIES = list(CFG.evaluate)
# Held-out trajectories (config `heldout`): rolled out beside the evaluation ones for
# generalisation only; the paper's tables and figures stay on TRAJECTORIES.
HELDOUT = list(CFG.heldout)
ROLLOUT_TRAJECTORIES = TRAJECTORIES + HELDOUT
CONTROLLERS = list(CFG.controllers)
SEEDS = list(CFG.seeds)
# The config each TD3 controller trains and flies with (td3_paper: the paper's recipe), checked
# here with the rest before any job runs.
TD3_RUN = [c for c in CONTROLLERS if c in TD3_CONTROLLERS]
RECIPES = {c: recipe_config(CFG, c, workflow.basedir) for c in TD3_RUN}


# The rules whose jobs Snakemake's between-workflow cache stores and fetches in this run
# (`--cache` with SNAKEMAKE_OUTPUT_CACHE set; workflow/cache.py): none without it. Their params
# carry what the cache's key must hash beyond a job's script: the library and the packages.
CACHED = cached_rules(workflow.workflow_settings.cache, os.environ)
CODE = code_fingerprint(workflow.basedir) if CACHED else None


def cached(name):
    """Whether this run caches the rule `name`, as its `cache` directive says. False without
    --cache, where Snakemake would warn of each rule flagged for a cache it does not use."""
    return name in CACHED


def cache_params(name):
    """What the params of the rule `name` add where this run caches it (the code fingerprint,
    for the key), and nothing otherwise, so that the params, and Snakemake's reruns, are the
    same as without the cache."""
    return {"code": CODE} if name in CACHED else {}


def benchmarked(name, path):
    """Give the rule `name` its benchmark file `path` unless this run caches it. Snakemake
    refuses a cached rule a benchmark (a job taken from the cache has no time to record), and a
    directive cannot be left out of a rule by a condition, so the cached rules name theirs
    here, after the rule. Their jobs are then timed by their provenance.json (the report's cost
    table)."""
    if name not in CACHED:
        target = getattr(rules, name).rule
        target.benchmark_modifier = workflow.modifier.path_modifier
        target.benchmark = path


wildcard_constraints:
    trajectory="|".join(ROLLOUT_TRAJECTORIES),
    controller="|".join(["pd", "pd_tuned", "pi", "pi_tuned", *TD3_CONTROLLERS]),
    seed=r"\d+",


def all_rollouts():
    return expand(
        f"{RESULTS}/rollouts/{{trajectory}}/{{controller}}/seed{{seed}}.csv",
        trajectory=ROLLOUT_TRAJECTORIES,
        controller=CONTROLLERS,
        seed=SEEDS,
    )


# The fronts (src/vtd3/analysis/front.py): one point per member of a family, PD's (pd_front) or a
# PI's (pi_front), flown at the first seed.
FRONT_SEED = SEEDS[0]


def front_members(family=PD_FRONT):
    return range(len(front_family(CFG, family)))


def front_points(family=PD_FRONT):
    return expand(f"{RESULTS}/{family.section}/point{{point}}.json", point=front_members(family))


def flown_config(name):
    """The config controller `name` flies with: a TD3's recipe (td3_paper's is the paper's),
    else the study's."""
    if name not in TD3_CONTROLLERS:
        return CFG
    return RECIPES.get(name) or recipe_config(CFG, name, workflow.basedir)


def declared_config(rule, recipe=None, controllers=()):
    """The `params.config` of `rule`'s jobs (workflow/reads.py, job_slice): the values of what
    the rule declares it reads. Snakemake reruns a job when they change; the job reads nothing
    else (vtd3.config.job_config)."""
    return lambda wildcards: job_slice(rule, dict(wildcards.items()), CFG, flown_config, recipe,
                                       controllers)


def all_metrics():
    return expand(
        f"{RESULTS}/metrics/{{trajectory}}/{{controller}}/seed{{seed}}.json",
        trajectory=ROLLOUT_TRAJECTORIES,
        controller=CONTROLLERS,
        seed=SEEDS,
    )


def detector_model():
    """The file the configured detector.runtime loads: best.pt for torch, else its export."""
    if CFG.detector.runtime == "torch":
        return f"{RESULTS}/detector/weights/best.pt"
    return str(model_path(f"{RESULTS}/detector/export", CFG.detector.runtime,
                          CFG.detector.precision))


def detector_model_outputs():
    """The files beside an OpenVINO model's graph, by name: its weights and ultralytics'
    metadata."""
    if CFG.detector.runtime != "openvino":
        return {}
    folder = Path(detector_model()).parent
    return {"model_bin": str(folder / "best.bin"), "model_metadata": str(folder / "metadata.yaml")}


def detector_model_files():
    """The files beside an OpenVINO model's graph."""
    return list(detector_model_outputs().values())


def export_targets():
    """The exported detector's val metrics, where the configured perception runs it."""
    if CFG.perception not in DETECTOR_PERCEPTIONS or CFG.detector.runtime == "torch":
        return []
    return [f"{RESULTS}/detector/export_metrics.json"]


def perception_files(perception):
    """Files a job needs to fly `perception`: the trained detector for yolo and yolo_raw, as the
    configured detector.runtime loads it."""
    if perception not in DETECTOR_PERCEPTIONS:
        return {}
    return {"weights": detector_model(), "weights_files": detector_model_files()}


def perception_inputs(wildcards):
    """Files a job needs for the configured perception."""
    return perception_files(CFG.perception)


def training_box_inputs(wildcards):
    """Files a TD3 training needs for its boxes: those of the configured perception where its
    recipe renders (env.box: perception), the fitted detector box noise on the fast path."""
    env = RECIPES[wildcards.td3].env
    if env.box == "perception":
        return perception_inputs(wildcards)
    if env.box_noise == "detector":
        return {"box_noise": f"{RESULTS}/detector/box_noise.json"}
    return {}


def td3_stages(td3):
    """The random, noisy and pure-policy steps of a TD3 controller's recipe (Fig. 10's caption),
    whether or not the config runs it."""
    params = (RECIPES.get(td3) or recipe_config(CFG, td3, workflow.basedir)).td3
    return [params.random_steps, params.noise_steps, params.policy_steps]


def training_perception(td3):
    """What a TD3 controller's training sees: the configured perception on rendered frames, or
    the fast path's projected boxes."""
    return CFG.perception if RECIPES[td3].env.box == "perception" else "projected"


def controller_inputs(wildcards, rollouts=f"{RESULTS}/rollouts"):
    """Files a rollout needs for its controller: the TD3 policy of that controller trained with
    the same seed; the searched PD gains and, beside pd, pd's log of the same run under
    `rollouts` (the folder of the same perception's rollouts), which it copies where the search
    kept the hand gains; or the PI gains picked from PI's front (rule tune_pi)."""
    if wildcards.controller in TD3_CONTROLLERS:
        policy = f"{wildcards.controller}/seed{wildcards.seed}"
        return {"model": f"{RESULTS}/controller/{policy}/model.zip"}
    if wildcards.controller == "pd_tuned":
        inputs = {"gains": f"{RESULTS}/controller/pd_tuned/gains.json"}
        if "pd" in CONTROLLERS:
            # Where the search kept the hand gains this rollout is pd's, and copies its log
            # (scripts/rollout.py) instead of flying the same PD again.
            inputs["pd_log"] = f"{rollouts}/{wildcards.trajectory}/pd/seed{wildcards.seed}.csv"
        return inputs
    if wildcards.controller == "pi_tuned":
        return {"gains": f"{RESULTS}/controller/pi_tuned/gains.json"}
    return {}


# Memory and time limits of every rule, for a cluster (profiles/slurm).
include: "resources.smk"

# The categories of the HTML report (`snakemake --report`), after the paper's sections. Its menu
# sorts them by name, so these put the write-up first and the sections in the paper's order (no
# colon: a category's name is also a link target in the captions' reStructuredText).
REPORT_DOCUMENT = "Reproduction report"
REPORT_PERCEPTION = "Section 4.1 Perception"
REPORT_TD3 = "Section 4.2 TD3 training"
REPORT_COMPARISON = "Section 4.3 Comparison"
REPORT_ALL_TRAJECTORIES = "All trajectories"
