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
    raise ValueError(f"unknown controller {name!r}; expected one of: pd")


def make_perception(cfg: Config, name: str, inputs: Mapping[str, Any]) -> PerceptionFactory:
    if name == "oracle":
        return lambda flight: OraclePerception(flight.uid)
    raise ValueError(f"unknown perception {name!r}; expected one of: oracle")
