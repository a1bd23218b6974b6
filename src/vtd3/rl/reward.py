"""The TD3 reward: the paper's Section 3.4.4, Eqs. (9)-(12), a dense tracking penalty, or one
priced in the evaluation's own terms from what the training simulator knows.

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

    R          = We Rerror + Wc C
    Rerror     = -(|s1,t| + min(|s2,t|, 1)) / 2                                 in [-1, 0]

`reward.form: privileged` (not in the paper; `reward.privileged_weights` = (Wx, Wy)):

    R          = Wx Rx + Wy Ry + Wc C
    Rx         = -mean_k min(|x_drone,k - x_car,k|, D)                          in [-D, 0] m
    Ry         = -mean_k min(|y_car,k - y_drone,k - D|, D)                      in [-D, 0] m

over the step's log samples k after the command was set (t0 + dt, ..., t0 + period; dt =
sim.log_period_s), D = sim.desired_distance: the metrics' Xdif and Ydif, so that an episode's
mean of -Rx is its Xdif (analysis/metrics.py). The training simulator knows where the car is;
the actor still sees (s1, s2) alone, and a rollout computes no reward.

The change term C (`reward.change_of`) is one of three, each per axis and summed over x and y,
or with `reward.change_weights` = (Wc_x, Wc_y) weighed per axis, Wc C = Wc_x C_x + Wc_y C_y:

    command       Rchange = -((a_t - a_t-1) / Max)^2 / 8                 in [-1/2, 0] an axis
    velocity      Rjitter = -mean_k (v_k+1 - v_k)^2                     (m/s)^2
    acceleration  Rjerk   = -mean_k ((v_k+1 - 2 v_k + v_k-1) / dt^2)^2  (m/s^3)^2

on the drone's measured velocity v at the log rate, as the metrics' JvX, JvY and JrmsX, JrmsY
take it: the differences that end at each of the step's samples after t0 (Rjitter), and the
second differences centred on each of its samples from t0 on (Rjerk), so that every difference
of a flight counts in exactly one step and an episode's mean of -Rjitter on an axis is that
axis's Jv squared, of -Rjerk its Jrms squared. A mean square rather than an RMS, because squares
add up over the steps to the metric and per-step RMS values do not. Each difference is clipped,
so each term is bounded: a change of command at 2 Max (the most it can jump), of velocity at
A dt and a second difference at 2 A dt, A = reward.max_acceleration.

Rs is a potential difference (Ng et al. 1999): summed over an episode it is |s_0| - |s_T|, so a
path that chatters around the target costs no more than one that holds still. Rerror prices the
error itself on every step, as dense-reward trackers do (Luo et al. 2018), Rx and Ry price it in
the evaluation's metres, and C the change that chatter is made of. All are bounded, so a
lost-target penalty below the worst return of going on makes losing the car never pay (config
check): -(We + Wc_x f_x + Wc_y f_y) / (1 - gamma) for the dense form and
-((Wx + Wy) D + Wc_x f_x + Wc_y f_y) / (1 - gamma) for the privileged one, with f an axis's
floor of C: 1/2 for Rchange, or max_increment^2 / 8 with incremental actions (td3.action:
increment, which change each axis by at most max_increment Max a step), (A dt)^2 for Rjitter and
(2 A / dt)^2 for Rjerk.

Every step computes all nine terms, whichever form pays, so a training log shows what each form
would have said.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtd3.config import RewardParams


@dataclass(frozen=True)
class StepTrack:
    """What the simulator measured over one control step at the log rate `dt` (s), for the
    terms a box cannot give. `velocity`: the drone's horizontal velocity (vx, vy) in m/s at the
    log sample before the step, at each of the step's samples from its start and at its end
    (period / dt + 2 rows). `gap`: the car's position minus the drone's, (x, y) in m, at each
    sample after the command was set, the step's end included (period / dt rows)."""

    velocity: np.ndarray
    gap: np.ndarray
    dt: float


@dataclass(frozen=True)
class RewardTerms:
    """The nine terms of one step's reward (each summed over both axes) and the configured
    form's total."""

    Rs: float
    Rspeed: float
    Rstability: float
    Rerror: float
    Rchange: float
    Rjitter: float
    Rjerk: float
    Rx: float
    Ry: float
    total: float


TERMS = ("Rs", "Rspeed", "Rstability", "Rerror", "Rchange", "Rjitter", "Rjerk", "Rx", "Ry")
CHANGE_TERMS = {"command": "Rchange", "velocity": "Rjitter", "acceleration": "Rjerk"}
"""The change term C that each `reward.change_of` pays."""


class TrackingReward:
    """R(s_t-1, a_t-1, a_t, s_t, track) of the configured `form`, thresholds and weights, with
    `desired_distance` D (m) the following distance of Ry."""

    def __init__(self, params: RewardParams, max_speed: float, desired_distance: float) -> None:
        self.p = params
        self.max_speed = max_speed
        self.fast = params.fast_fraction * max_speed  # 0.9 Maxaction, m/s
        self.desired_distance = desired_distance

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

    def change(self, prev_command: np.ndarray, command: np.ndarray) -> np.ndarray:
        """What Rchange costs on (x, y): the squared change of command in units of Max, over 8."""
        step = (np.asarray(command) - np.asarray(prev_command)) / self.max_speed
        return np.clip(step, -2.0, 2.0) ** 2 / 8.0

    def jitter(self, track: StepTrack) -> np.ndarray:
        """What Rjitter costs on (x, y): the mean square of the measured velocity's change over
        each log period that ends in the step, in (m/s)^2, each change clipped at A dt."""
        limit = self.p.max_acceleration * track.dt
        changes = np.diff(track.velocity[1:], axis=0)
        return np.mean(np.clip(changes, -limit, limit) ** 2, axis=0)

    def jerk(self, track: StepTrack) -> np.ndarray:
        """What Rjerk costs on (x, y): the mean square of the measured velocity's second
        difference over dt^2, centred on each of the step's samples, in (m/s^3)^2, each clipped
        at 2 A / dt."""
        limit = 2.0 * self.p.max_acceleration / track.dt
        v = track.velocity
        jerks = (v[2:] - 2.0 * v[1:-1] + v[:-2]) / track.dt**2
        return np.mean(np.clip(jerks, -limit, limit) ** 2, axis=0)

    def offsets(self, track: StepTrack) -> np.ndarray:
        """What Rx and Ry cost: the mean lateral offset and the mean error to the following
        distance D over the step's samples after the command was set, in m, each clipped at D."""
        D = self.desired_distance
        errors = np.abs(track.gap - np.array([0.0, D]))
        return np.mean(np.minimum(errors, D), axis=0)

    def priced_change(self, cost: np.ndarray) -> float:
        """Wc C: minus the change term's `cost` on (x, y), weighed per axis by
        `change_weights`, or by dense_weights' Wc on its sum."""
        if self.p.change_weights is None:
            return self.p.dense_weights[1] * -float(np.sum(cost))
        return -float(np.dot(self.p.change_weights, cost))

    def __call__(self, prev: np.ndarray, prev_command: np.ndarray, command: np.ndarray,
                 state: np.ndarray, track: StepTrack) -> RewardTerms:
        """The reward of moving from `prev` to `state` under `command` = (vx, vy) in m/s,
        the step after `prev_command`, with what the simulator measured over it in `track`."""
        prev, prev_command, command, state = (np.asarray(a, dtype=float)
                                              for a in (prev, prev_command, command, state))
        costs = {"Rchange": self.change(prev_command, command), "Rjitter": self.jitter(track),
                 "Rjerk": self.jerk(track)}
        Rx, Ry = (-float(offset) for offset in self.offsets(track))
        terms = {"Rs": self.distance(prev, state), "Rspeed": self.speed(prev, command),
                 "Rstability": self.stability(prev, command), "Rerror": self.error(state),
                 **{name: -float(np.sum(cost)) for name, cost in costs.items()},
                 "Rx": Rx, "Ry": Ry}
        if self.p.form == "paper":
            W1, W2, W3 = self.p.weights
            total = W1 * terms["Rs"] + W2 * terms["Rspeed"] + W3 * terms["Rstability"]
        else:
            change = self.priced_change(costs[CHANGE_TERMS[self.p.change_of]])
            if self.p.form == "dense":
                total = self.p.dense_weights[0] * terms["Rerror"] + change
            else:
                Wx, Wy = self.p.privileged_weights
                total = Wx * Rx + Wy * Ry + change
        return RewardTerms(**terms, total=total)
