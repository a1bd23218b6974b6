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
"""

from __future__ import annotations

import numpy as np

from vtd3.config import PIParams

# vx follows +s1 (car right of centre), vy follows -s2 (box too small: car too far).
SIGNS = np.array([1.0, -1.0])


class PIController:
    def __init__(self, params: PIParams, period_s: float, max_speed: float) -> None:
        self.kp = np.array(params.kp) * SIGNS
        self.ki = np.array(params.ki) * SIGNS
        self.lost_target = params.lost_target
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
        change = np.zeros(2) if self._prev is None else s - self._prev
        self._prev = s
        step = self.ki * s * self.period + self.kp * change
        self._last = np.clip(self._last + step, -self.max_speed, self.max_speed)
        return self._last.copy()
