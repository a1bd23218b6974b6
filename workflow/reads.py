"""What each rule's job reads of the config: the one declaration the rules' `params` are built
from, so that Snakemake's params trigger reruns a job when, and only when, something it reads
changes.

Each entry of `READS` lists what the rule's job reads: a top-level key of the config (`"pd"`: all
of it) or one key of a section (`"detector.imgsz"`; for `trajectories`, a trajectory's name).
Entries may name the job's wildcards (`"trajectories.{trajectory}"`), and three tokens stand for
what depends on the job: `CONTROLLER`, what the job's controller reads (`controller_reads`),
`RECIPE`, what building a TD3's config reads (`recipe_reads`), and `EVALUATED`, the evaluation
trajectories. A job builds its config through `vtd3.config.job_config`, which refuses to read
anything its rule leaves out, so a declaration that misses a key fails the job that reads it
(the smoke run of the test suite runs every job that way; tests/test_reads.py checks that a
change of each section plans exactly the jobs whose declared values change).

A job whose controller is a TD3 reads the config that TD3 trains and flies with
(`vtd3.config.recipe_config`: td3_paper's td3, reward and env come from its recipe file), so its
params carry that config's values.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from vtd3.analysis.front import FAMILIES
from vtd3.config import TD3_CONTROLLERS, Config

CONTROLLER = "<controller>"
RECIPE = "<recipe>"
EVALUATED = "<evaluated>"
# The whole config: the report states the setup and the departures that apply to it.
WHOLE = "*"

# What the physics of a flight reads: the world, the drone, its cascade and the car.
FLIGHT = ("sim", "drone", "px4", "vehicle", "camera")
# What the detector in the loop reads, where the configured perception runs it: how best.pt runs
# and at what size (the model file itself, of detector.precision's export, is the job's input).
DETECTION = ("perception", "detector.runtime", "detector.imgsz", "tracker", "device")

# The tables' intervals: the report section's bootstrap keys.
BOOTSTRAP = ("report.confidence", "report.bootstrap_resamples", "report.bootstrap_seed",
             "report.bootstrap_method")
# The detector's training: every key of `detector` but how best.pt is run (runtime, precision).
DETECTOR_TRAINING = tuple(f"detector.{key}" for key in (
    "model", "weights", "epochs", "batch", "nbs", "imgsz", "optimizer", "lr0", "lrf", "cos_lr",
    "momentum", "weight_decay", "warmup_epochs", "fliplr", "scale", "mosaic", "close_mosaic",
    "threads", "workers", "cache", "seed"))

READS: dict[str, tuple[str, ...]] = {
    "render_dataset": ("dataset", "sim", "camera", "vehicle", "px4", "drone"),
    "fig07_dataset": (),
    "train_detector": (*DETECTOR_TRAINING, "device"),
    "export_detector": ("detector", "device"),
    "fit_box_noise": ("detector.imgsz", "tracker", "device"),
    "fig08_detector_training": (),
    "fig09_detections": ("detector.imgsz", "tracker", "device"),
    "train_td3": (*FLIGHT, *DETECTION, "td3", "reward", "env", CONTROLLER),
    "fig10_td3_training": ("td3", RECIPE),
    "fig17_policy_map": ("td3", "sim", CONTROLLER),
    "tune_pd": ("pd_search", "pd", *FLIGHT),
    "rollout": (*FLIGHT, *DETECTION, "trajectories.{trajectory}", CONTROLLER),
    "metrics": ("sim", "px4", "vehicle", "trajectories.{trajectory}"),
    "pd_front_point": (*FLIGHT, *DETECTION, "{family}", CONTROLLER, EVALUATED),
    "pd_front": (),
    "tune_pi": (),
    "tables": BOOTSTRAP,
    "claims_check": ("report.tolerance_pp", *BOOTSTRAP),
    "fig11_trajectories": ("evaluate", "vehicle", "drone", EVALUATED),
    "fig12_tracking": ("sim", "px4"),
    "fig_bars": (),
    "report": (WHOLE,),
    "publish": (),
    "matched": BOOTSTRAP,
    "pi_vs_pd": (),
    "fig18_pd_front": (),
    "video": (*FLIGHT, *DETECTION, "trajectories.{trajectory}", CONTROLLER),
    "comparison_video": (*FLIGHT, *DETECTION, "trajectories.{trajectory}", CONTROLLER),
    "ablation_rollout": (*FLIGHT, *DETECTION, "trajectories.{trajectory}", CONTROLLER),
    "ablation_metrics": ("sim", "px4", "vehicle", "trajectories.{trajectory}"),
    "ablation_perception": BOOTSTRAP,
}


def recipe_reads(name: str) -> tuple[str, ...]:
    """What building controller `name`'s config reads: where td3_paper's recipe is."""
    return ("td3_paper",) if name == "td3_paper" else ()


def controller_reads(name: str, td3_action: str | None = None) -> tuple[str, ...]:
    """What controller `name` reads when it flies: its gains' section, and for a TD3 its
    recipe's td3 section (and where its recipe is), with PD's where it acts on PD's command
    (`td3_action`, its recipe's td3.action, is residual)."""
    if name in ("pd", "pd_tuned"):
        return ("pd",)
    if name in ("pi", "pi_tuned"):
        return ("pi",)
    if td3_action is None:
        raise ValueError(f"controller {name!r}: neither a gains section nor a TD3 action")
    return ("td3", *recipe_reads(name), *(("pd",) if td3_action == "residual" else ()))


def job_reads(rule: str, wildcards: Mapping[str, str], evaluated: Iterable[str],
              controller: tuple[str, ...] = (), recipe: tuple[str, ...] = ()) -> list[str]:
    """The keys a job of `rule` with `wildcards` reads, in the declaration's order, its tokens
    resolved: `controller`, what the job's controller reads (`controller_reads`); `recipe`,
    what building its config reads (`recipe_reads`); `evaluated`, the evaluation
    trajectories."""
    keys: list[str] = []
    for entry in READS[rule]:
        if entry == CONTROLLER:
            keys += controller
        elif entry == RECIPE:
            keys += recipe
        elif entry == EVALUATED:
            keys += [f"trajectories.{t}" for t in evaluated]
        else:
            keys.append(entry.format(**wildcards))
    return list(dict.fromkeys(keys))


def config_slice(raw: Mapping[str, Any], keys: Iterable[str]) -> dict[str, Any]:
    """The values of `keys` in the validated config `raw`: what a job's params carry."""
    keys = list(keys)
    if WHOLE in keys:
        return {WHOLE: dict(raw)}
    out: dict[str, Any] = {}
    for key in keys:
        section, _, sub = key.partition(".")
        out[key] = raw[section][sub] if sub else raw[section]
    return out


def job_slice(rule: str, wildcards: Mapping[str, str], cfg: Config,
              flown: Callable[[str], Config], recipe: str | None = None,
              controllers: Sequence[str] = ()) -> dict[str, Any]:
    """The `params.config` of a job of `rule` with `wildcards`: the values of what it reads,
    from the config its controller flies with (`flown(name)`: a TD3's recipe config, else
    `cfg`). Its controller is the wildcard `controller` or `td3`, its front's family's, or
    `recipe` (td3_paper's figures); a job that flies several (`controllers`: the comparison
    video) reads each one's, a value that differs from an earlier controller's as
    `key@controller` (td3_paper's td3 beside td3's)."""
    family = wildcards.get("family")
    name = (FAMILIES[family].controller if family else None) or recipe or \
        wildcards.get("controller") or wildcards.get("td3")
    out: dict[str, Any] = {}
    for each in controllers or [name]:
        source = flown(each) if each else cfg
        action = source.td3.action if each in TD3_CONTROLLERS else None
        reads = job_reads(rule, wildcards, cfg.evaluate,
                          controller_reads(each, action) if each else (),
                          recipe_reads(each) if each else ())
        for key, value in config_slice(source.raw, reads).items():
            out[key if out.get(key, value) == value else f"{key}@{each}"] = value
    return out
