"""The PD baseline of the paper: (s1, s2) -> (vx, vy) setpoint.

    vx =  kp_x s1 + kd_x ds1/dt          (car right of centre -> move +x)
    vy = -kp_y s2 - kd_y ds2/dt          (box too small -> car too far -> move +y)

The derivative is the backward difference over one control period. Both outputs are clipped
to the max speed. `beta` (per axis, default 0) low-passes the command flown,
a_t = beta a_t-1 + (1 - beta) PD(s_t): the box's size is noisy, and the derivative passes that
noise straight into the y command. When perception reports no target, `lost_target` decides:
`hover` commands zero velocity (the drone stops and waits for the car to reappear), `hold` keeps
the last command; either way the filter goes on from the command flown. The derivative restarts
after a loss instead of differencing across the gap.

`Gains` are a PD's four numbers as the gain search writes them (`gains.json`, read back by
`read_gains` for controller pd_tuned); the rest of the controller is the config's.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vtd3.config import PDParams

# vx follows +s1 (car right of centre), vy follows -s2 (box too small: car too far).
SIGNS = np.array([1.0, -1.0])


class StateFeedback:
    """What a classical controller on (s1, s2) does around its law (PD's here, PI's in pi.py):
    the lost-target policy (`hover` commands zero, `hold` keeps the last command), the previous
    state forgotten after a loss so that a difference restarts instead of spanning the gap, and
    the last command kept, which the law may read (PD's low-pass, PI's velocity form)."""

    def __init__(self, lost_target: str, period_s: float, max_speed: float) -> None:
        self.lost_target = lost_target
        self.period = period_s
        self.max_speed = max_speed
        self.reset()

    def reset(self) -> None:
        self._prev: np.ndarray | None = None
        self._last = np.zeros(2)

    def act(self, state: tuple[float, float] | None) -> np.ndarray:
        if state is None:
            self._prev = None
            if self.lost_target == "hover":
                self._last = np.zeros(2)
            return self._last.copy()
        s = np.asarray(state, dtype=float)
        prev, self._prev = self._prev, s
        self._last = self.command(s, prev)
        return self._last.copy()

    def command(self, s: np.ndarray, prev: np.ndarray | None) -> np.ndarray:
        """The law's command for state `s` after `prev` (None: the first state, or the first
        after a loss)."""
        raise NotImplementedError


class PDController(StateFeedback):
    def __init__(self, params: PDParams, period_s: float, max_speed: float) -> None:
        self.kp = np.array(params.kp) * SIGNS
        self.kd = np.array(params.kd) * SIGNS
        self.beta = np.array(params.beta, dtype=float)
        super().__init__(params.lost_target, period_s, max_speed)

    def command(self, s: np.ndarray, prev: np.ndarray | None) -> np.ndarray:
        ds = np.zeros(2) if prev is None else (s - prev) / self.period
        command = np.clip(self.kp * s + self.kd * ds, -self.max_speed, self.max_speed)
        if self.beta.any():  # exactly PD's command where there is no filter
            command = self.beta * self._last + (1.0 - self.beta) * command
        return command


class GainsFileError(ValueError):
    """A gains.json is missing, not JSON, or holds no valid gains; the message names it."""


@dataclass(frozen=True)
class Gains:
    """PD gains of both axes: kp and kd of (s1 -> vx, s2 -> vy)."""

    kp: tuple[float, float]
    kd: tuple[float, float]

    def params(self, base: PDParams) -> PDParams:
        """The controller `base` (the config's `pd`) with these gains."""
        return dataclasses.replace(base, kp=self.kp, kd=self.kd)

    def as_dict(self) -> dict[str, list[float]]:
        return {"kp": list(self.kp), "kd": list(self.kd)}


def gain_pair(data: Mapping[str, Any], key: str, path: Path) -> tuple[float, float]:
    """The gain `key` of a gains or front-point file as a pair (x, y), refusing one that is not
    a pair of finite non-negative numbers with the file named."""
    value = data.get(key)
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        raise GainsFileError(f"gains file {path}: {key!r} must be a pair of numbers, got "
                             f"{value!r}")
    if not all(math.isfinite(v) and v >= 0 for v in value):
        raise GainsFileError(f"gains file {path}: {key!r} must be finite and non-negative, got "
                             f"{value!r}")
    return float(value[0]), float(value[1])


def gains_file(path: Path) -> dict[str, Any]:
    """The object of a gains.json (pd_tuned's or pi_tuned's), refusing a file no job can have
    written (none, empty, not JSON, not an object) with the file named."""
    if not path.is_file():
        raise GainsFileError(f"gains file {path} does not exist")
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise GainsFileError(f"gains file {path} is not readable JSON: {err}") from err
    if not isinstance(data, dict):
        raise GainsFileError(f"gains file {path} holds {type(data).__name__}, not an object")
    return data


def read_gains(path: str | os.PathLike[str]) -> Gains:
    """The tuned gains of a gains.json, refusing a file the search cannot have written (none,
    empty, not JSON, without kp and kd as pairs of finite non-negative numbers)."""
    path = Path(path)
    data = gains_file(path)
    return Gains(kp=gain_pair(data, "kp", path), kd=gain_pair(data, "kd", path))
