"""The PD baseline of the paper: (s1, s2) -> (vx, vy) setpoint.

    vx =  kp_x s1 + kd_x ds1/dt          (car right of centre -> move +x)
    vy = -kp_y s2 - kd_y ds2/dt          (box too small -> car too far -> move +y)

The derivative is the backward difference over one control period. Both outputs are clipped
to the max speed. When perception reports no target, `lost_target` decides: `hover` commands
zero velocity (the drone stops and waits for the car to reappear), `hold` keeps the last command.
The derivative restarts after a loss instead of differencing across the gap.
"""

from __future__ import annotations

import numpy as np

from vtd3.config import PDParams


class PDController:
    def __init__(self, params: PDParams, period_s: float, max_speed: float) -> None:
        self.kp = np.array(params.kp) * np.array([1.0, -1.0])
        self.kd = np.array(params.kd) * np.array([1.0, -1.0])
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
        ds = np.zeros(2) if self._prev is None else (s - self._prev) / self.period
        self._prev = s
        self._last = np.clip(self.kp * s + self.kd * ds, -self.max_speed, self.max_speed)
        return self._last.copy()
