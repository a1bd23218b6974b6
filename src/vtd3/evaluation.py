"""Build the controller and the perception a rollout job asks for, by name.

The one place that maps the config's names (`pd`, `td3`; `oracle`, `yolo`) to objects, so the
rollout job and the tests pick them the same way.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vtd3.config import Config
from vtd3.control.pd import PDController
from vtd3.perception.oracle import OraclePerception
from vtd3.rollout import Controller, PerceptionFactory


def make_controller(cfg: Config, name: str, inputs: Mapping[str, Any]) -> Controller:
    if name == "pd":
        return PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed).act
    if name == "td3":
        # Imported here so that pd runs never import torch and stable-baselines3.
        from vtd3.control.td3 import TD3Controller

        model = inputs.get("model")  # .get: works on dicts and on Snakemake's input list
        if model is None:
            raise ValueError("controller 'td3' needs inputs['model'], the trained model.zip")
        return TD3Controller(model, cfg.sim.max_speed, cfg.td3).act
    raise ValueError(f"unknown controller {name!r}; expected one of: pd, td3")


def make_perception(cfg: Config, name: str, inputs: Mapping[str, Any]) -> PerceptionFactory:
    if name == "oracle":
        return lambda flight: OraclePerception(flight.uid)
    if name == "yolo":
        # Imported here so that oracle runs never import ultralytics.
        from vtd3.perception.detector import load_detector
        from vtd3.perception.tracker import YoloDetector, YoloPerception

        weights = inputs.get("weights")  # .get: works on dicts and on Snakemake's input list
        if weights is None:
            raise ValueError("perception 'yolo' needs inputs['weights'], the trained detector")
        # One model per job; a fresh tracker (and target lock) per flight.
        detector = YoloDetector(load_detector(weights), cfg.detector.imgsz,
                                cfg.tracker.track_low_thresh)
        return lambda flight: YoloPerception(detector, cfg.tracker)
    raise ValueError(f"unknown perception {name!r}; expected one of: oracle, yolo")
