"""A velocity-form PI on the state: (s1, s2) -> (vx, vy) setpoint, the classical reference with
memory beside the paper's PD.

    a_t = a_t-1 + ki s_t T + kp (s_t - s_t-1)        per axis, T the control period

with PD's signs (vx follows +s1, vy follows -s2) and a_t clipped to the max speed.

Why integral action: a PD's command is a function of the current error, so to fly at a car's
constant speed v it must keep an error of v / kp (a lag behind the car that no kp removes
without the jitter of a stiff PD). The integral keeps raising the command while any error
remains, so behind a car at constant speed the error goes to zero.

Why the velocity form: the last command is the integrator's whole state, so there is nothing
else to wind up or reset. The command flown is the clipped one, so at the speed limit the
integral stops growing (anti-windup) and leaves the limit on the first step the error falls.
And it is bumpless: the difference s_t - s_t-1 restarts after a reset or a loss (the first
step back adds the integral term alone), so the command never jumps on (re)acquiring the car.
When perception reports no target, `lost_target` decides as PD's does: `hover` sets the
command to zero, `hold` keeps the last one.

Controller `pi` flies the config's gains; `pi_tuned` flies those picked from PI's own front
(analysis/pi_vs_pd.py, rule tune_pi), which `read_pi_gains` reads back from their gains.json.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np

from vtd3.config import PIParams
from vtd3.control.pd import SIGNS, StateFeedback, gain_pair, gains_file


class PIController(StateFeedback):
    def __init__(self, params: PIParams, period_s: float, max_speed: float) -> None:
        self.kp = np.array(params.kp) * SIGNS
        self.ki = np.array(params.ki) * SIGNS
        super().__init__(params.lost_target, period_s, max_speed)

    def command(self, s: np.ndarray, prev: np.ndarray | None) -> np.ndarray:
        change = np.zeros(2) if prev is None else s - prev
        step = self.ki * s * self.period + self.kp * change
        return np.clip(self._last + step, -self.max_speed, self.max_speed)


def read_pi_gains(path: str | os.PathLike[str], base: PIParams) -> PIParams:
    """Controller pi_tuned's PI: the config's `pi` (`base`, whose lost_target it keeps) with kp
    and ki of the gains.json rule tune_pi writes, refusing a file it cannot have written (none,
    not JSON, kp or ki not pairs of finite non-negative numbers) with the file named
    (GainsFileError)."""
    path = Path(path)
    data = gains_file(path)
    return dataclasses.replace(base, kp=gain_pair(data, "kp", path),
                               ki=gain_pair(data, "ki", path))
