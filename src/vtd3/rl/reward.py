"""The TD3 reward: the paper's Section 3.4.4, Eqs. (9)-(12), or a dense tracking penalty.

`reward.form: paper` (Eqs. 9-12, taken on magnitudes):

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

`reward.form: dense` (not in the paper; `reward.dense_weights` = (We, Wc)):

    R          = We Rerror + Wc Rchange
    Rerror     = -(|s1,t| + min(|s2,t|, 1)) / 2                                 in [-1, 0]
    Rchange    = -|(a_t - a_t-1) / Max|^2 / 8                                   in [-1, 0]

Rs is a potential difference (Ng et al. 1999): summed over an episode it is |s_0| - |s_T|, so a
path that chatters around the target costs no more than one that holds still. Rerror prices the
error itself on every step, as dense-reward trackers do (Luo et al. 2018), and Rchange the
change of command that chatter is made of. Both are bounded, so a lost-target penalty below
-(We + Wc) / (1 - gamma) makes losing the car never pay (config check); with incremental
actions (td3.action: increment) a step changes each axis by at most max_increment Max, so
Rchange >= -max_increment^2 / 4 and the bound is -(We + Wc max_increment^2 / 4) / (1 - gamma).

Every step computes all five terms, whichever form pays, so a training log shows what each
form would have said.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtd3.config import RewardParams


@dataclass(frozen=True)
class RewardTerms:
    """The five terms of one step's reward and the configured form's total."""

    Rs: float
    Rspeed: float
    Rstability: float
    Rerror: float
    Rchange: float
    total: float


TERMS = ("Rs", "Rspeed", "Rstability", "Rerror", "Rchange")


class TrackingReward:
    """R(s_t-1, a_t-1, a_t, s_t) of the configured `form`, thresholds and weights."""

    def __init__(self, params: RewardParams, max_speed: float) -> None:
        self.p = params
        self.max_speed = max_speed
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

    def error(self, state: np.ndarray) -> float:
        """Rerror: minus the mean of |s1| and |s2| (capped at 1) after the step."""
        return -0.5 * float(abs(state[0]) + min(abs(state[1]), 1.0))

    def change(self, prev_command: np.ndarray, command: np.ndarray) -> float:
        """Rchange: minus the squared change of command in units of Max, over its largest 8."""
        step = (np.asarray(command) - np.asarray(prev_command)) / self.max_speed
        return -float(np.sum(np.clip(step, -2.0, 2.0) ** 2)) / 8.0

    def __call__(self, prev: np.ndarray, prev_command: np.ndarray, command: np.ndarray,
                 state: np.ndarray) -> RewardTerms:
        """The reward of moving from `prev` to `state` under `command` = (vx, vy) in m/s,
        the step after `prev_command`."""
        prev, prev_command, command, state = (np.asarray(a, dtype=float)
                                              for a in (prev, prev_command, command, state))
        Rs = self.distance(prev, state)
        Rspeed = self.speed(prev, command)
        Rstability = self.stability(prev, command)
        Rerror = self.error(state)
        Rchange = self.change(prev_command, command)
        if self.p.form == "dense":
            We, Wc = self.p.dense_weights
            total = We * Rerror + Wc * Rchange
        else:
            W1, W2, W3 = self.p.weights
            total = W1 * Rs + W2 * Rspeed + W3 * Rstability
        return RewardTerms(Rs, Rspeed, Rstability, Rerror, Rchange, total)
