"""Build the controller and the perception a rollout job asks for, by name.

The one place that maps the config's names (`pd`, `pd_tuned`, `pi`, `pi_tuned`, `td3`,
`td3_paper`; `oracle`, `yolo`, `yolo_raw`; the training's `env.box`) to objects, so the jobs, the
benchmarks and the tests pick them the same way. pd_tuned and pi_tuned fly the config's `pd` and
`pi` with the gains of their gains.json (rules tune_pd and tune_pi).

`device` is a torch device or the config's device name (auto, cpu, cuda, cuda:N): it is resolved
here (vtd3.device.torch_device), and only for a controller or perception that runs torch, so
that PD and oracle runs never import torch; `threads` is the job's cores, for the detector.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vtd3.config import TD3_CONTROLLERS, Config, recipe_config
from vtd3.control.pd import PDController, read_gains
from vtd3.control.pi import PIController, read_pi_gains
from vtd3.device import torch_device
from vtd3.loop.rollout import Controller
from vtd3.perception.base import PerceptionFactory
from vtd3.perception.box_noise import BoxNoise, load_box_noise
from vtd3.perception.oracle import OraclePerception
from vtd3.perception.projected import ProjectedPerception

# The rule that writes each tuned controller's gains.json.
GAINS_RULES = {"pd_tuned": "tune_pd", "pi_tuned": "tune_pi"}


def _gains(name: str, inputs: Mapping[str, Any]) -> Any:
    """The gains.json in `inputs` of a tuned controller (.get: works on dicts and on
    Snakemake's input list)."""
    gains = inputs.get("gains")
    if gains is None:
        raise ValueError(f"controller {name!r} needs inputs['gains'], its gains.json (rule "
                         f"{GAINS_RULES[name]})")
    return gains


def make_controller(cfg: Config, name: str, inputs: Mapping[str, Any],
                    device: str = "cpu") -> Controller:
    if name == "pd":
        return PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed).act
    if name == "pd_tuned":
        params = read_gains(_gains(name, inputs)).params(cfg.pd)
        return PDController(params, cfg.sim.control_period_s, cfg.sim.max_speed).act
    if name == "pi":
        return PIController(cfg.pi, cfg.sim.control_period_s, cfg.sim.max_speed).act
    if name == "pi_tuned":
        params = read_pi_gains(_gains(name, inputs), cfg.pi)
        return PIController(params, cfg.sim.control_period_s, cfg.sim.max_speed).act
    if name in TD3_CONTROLLERS:
        # Imported here so that pd runs never import torch and stable-baselines3.
        from vtd3.control.td3 import TD3Controller, residual_base

        model = inputs.get("model")  # .get: works on dicts and on Snakemake's input list
        if model is None:
            raise ValueError(f"controller {name!r} needs inputs['model'], the trained model.zip")
        recipe = recipe_config(cfg, name)  # td3_paper flies as the paper's recipe trained it
        return TD3Controller(model, cfg.sim.max_speed, recipe.td3, residual_base(recipe),
                             torch_device(device), cfg.sim.control_period_s).act
    raise ValueError(f"unknown controller {name!r}; expected one of: pd, pd_tuned, pi, "
                     f"pi_tuned, {', '.join(TD3_CONTROLLERS)}")


def hand_pd_log(cfg: Config, name: str, inputs: Mapping[str, Any]) -> str | None:
    """The pd rollout log that is this rollout's, or None where it must be flown: for
    `pd_tuned` whose searched gains are the hand ones (the search kept them), given pd's log of
    the same trajectory and seed as inputs['pd_log']. A rollout is a function of its
    controller, perception and seed alone (tests/test_rollout.py flies both and compares), so
    flying the same PD again would only repeat pd's log at a rollout's cost."""
    if name != "pd_tuned" or inputs.get("pd_log") is None:
        return None
    same = read_gains(_gains(name, inputs)).params(cfg.pd) == cfg.pd
    return str(inputs.get("pd_log")) if same else None


def _detector(cfg: Config, name: str, inputs: Mapping[str, Any], device: str,
              threads: int | None) -> Any:
    """The trained YOLOv8 as the configured detector.runtime runs it (best.pt in torch on
    `device`, else its export, on the CPU), at the tracker's confidence floor: one model per job,
    shared by its flights."""
    # Imported here so that oracle runs never import ultralytics.
    from vtd3.perception.detector import load_detector
    from vtd3.perception.export import ExportedDetector
    from vtd3.perception.tracker import YoloDetector

    weights = inputs.get("weights")  # .get: works on dicts and on Snakemake's input list
    if weights is None:
        raise ValueError(f"perception {name!r} needs inputs['weights'], the trained detector "
                         "(best.pt, or its export for detector.runtime openvino or onnx)")
    if cfg.detector.runtime == "torch":
        return YoloDetector(load_detector(weights), cfg.detector.imgsz,
                            cfg.tracker.track_low_thresh, threads, torch_device(device))
    return ExportedDetector(weights, cfg.detector.imgsz, cfg.tracker.track_low_thresh, threads)


def make_perception(cfg: Config, name: str, inputs: Mapping[str, Any], device: str = "cpu",
                    threads: int | None = None) -> PerceptionFactory:
    if name == "oracle":
        return lambda flight: OraclePerception(flight.uid)
    if name == "yolo":
        from vtd3.perception.tracker import YoloPerception

        detector = _detector(cfg, name, inputs, device, threads)
        # A fresh tracker (and target lock) per flight.
        return lambda flight: YoloPerception(detector, cfg.tracker)
    if name == "yolo_raw":
        from vtd3.perception.raw import RawYoloPerception

        detector = _detector(cfg, name, inputs, device, threads)
        # BoT-SORT's first-association score, so that only the tracker differs from yolo.
        return lambda flight: RawYoloPerception(detector, cfg.tracker.track_high_thresh)
    raise ValueError(f"unknown perception {name!r}; expected one of: oracle, yolo, yolo_raw")


def training_box_noise(cfg: Config, inputs: Mapping[str, Any]) -> BoxNoise | None:
    """The fitted detector box noise the training fast path draws from, or None where the
    training renders (env.box: perception) or keeps exact boxes (env.box_noise: none)."""
    if cfg.env.box != "projected" or cfg.env.box_noise == "none":
        return None
    path = inputs.get("box_noise")
    if path is None:
        raise ValueError("env.box_noise: detector needs inputs['box_noise'], the fitted model")
    return load_box_noise(path)


def make_training_perception(cfg: Config, inputs: Mapping[str, Any], seed: int,
                             device: str = "cpu", threads: int | None = None,
                             ) -> PerceptionFactory:
    """What the TD3 training env sees: the configured perception on rendered frames, or with
    env.box: projected the projected box, perturbed by the detector's noise drawn from a
    generator of `seed`'s own."""
    if cfg.env.box == "perception":
        return make_perception(cfg, cfg.perception, inputs, device, threads)
    noise = training_box_noise(cfg, inputs)
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[1])
    return lambda flight: ProjectedPerception(flight, noise, rng)
