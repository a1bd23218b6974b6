"""The TD3 reward of paper Section 3.4.4, Eqs. (9)-(12), taken on magnitudes.

    R          = W1 Rs + W2 Rspeed + W3 Rstability                                        (9)
    Rs         = (|s1,t-1| - |s1,t|) + (|s2,t-1| - |s2,t|)                                (10)
    Rspeed     = +v  if (|s1| > 1.5 and |vx| > 0.9 Max) or (|s2| > 1.5 and |vy| > 0.9 Max)
                 -v  otherwise                                                             (11)
    Rstability = +v  if (|s1| < 0.015 and |vx| < 0.1) or (|s2| < 0.02 and |vy| < 0.1)
                 -v  otherwise                                                             (12)
                 (or, with `stability_axes: each`, +-v/2 per axis: both settled pay +v)

Rs pays progress toward the desired state. Rspeed and Rstability judge the command (vx, vy) in
m/s against the state it was chosen in (s_{t-1}): fly fast when far, be still when there, so
each depends only on the (state, action) pair TD3's critic sees. The paper gives neither the
weights W nor the unit v; both are config values (`reward` in config/schema.yaml).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtd3.config import RewardParams


@dataclass(frozen=True)
class RewardTerms:
    """The three components of one step's reward and their weighted sum."""

    Rs: float
    Rspeed: float
    Rstability: float
    total: float


class TrackingReward:
    """R(s_{t-1}, command, s_t) with the thresholds and weights of `RewardParams`."""

    def __init__(self, params: RewardParams, max_speed: float) -> None:
        self.p = params
        self.fast = params.fast_fraction * max_speed  # 0.9 Maxaction, m/s

    def distance(self, prev: np.ndarray, state: np.ndarray) -> float:
        """Eq. (10): how much closer to the desired state this step came."""
        return float(np.sum(np.abs(prev) - np.abs(state)))

    def speed(self, prev: np.ndarray, command: np.ndarray) -> float:
        """Eq. (11): +v when an axis is far off (|s| > 1.5) and flown at over 0.9 Max."""
        far = np.abs(prev) > self.p.far_state
        fast = np.abs(command) > self.fast
        return self.p.unit if bool(np.any(far & fast)) else -self.p.unit

    def stability(self, prev: np.ndarray, command: np.ndarray) -> float:
        """Eq. (12): +v when an axis is at its target and its command is nearly still; with
        `stability_axes: each`, +-v/2 per axis instead (settling both axes pays +v)."""
        settled = (np.abs(prev) < np.array([self.p.near_s1, self.p.near_s2])) & (
            np.abs(command) < self.p.still_speed)
        if self.p.stability_axes == "each":
            return self.p.unit * float(np.mean(np.where(settled, 1.0, -1.0)))
        return self.p.unit if bool(np.any(settled)) else -self.p.unit

    def __call__(self, prev: np.ndarray, command: np.ndarray, state: np.ndarray) -> RewardTerms:
        """The reward of moving from `prev` to `state` under `command` = (vx, vy) in m/s."""
        prev, command, state = (np.asarray(a, dtype=float) for a in (prev, command, state))
        Rs = self.distance(prev, state)
        Rspeed = self.speed(prev, command)
        Rstability = self.stability(prev, command)
        W1, W2, W3 = self.p.weights
        return RewardTerms(Rs, Rspeed, Rstability, W1 * Rs + W2 * Rspeed + W3 * Rstability)
