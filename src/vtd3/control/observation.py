"""What the TD3 actor and its critics see: one frame, built from the history of a flight.

Training (`rl.training.Observed`, a wrapper of the training env) and the rollouts' controller
(`control.td3.TD3Controller`) each own an `Observer` and feed it the same history: each state
seen, the command flown before it and PD's command for it (the residual's base). One builder
for both, so a policy sees in rollouts exactly what it was trained on. A frame holds, in this
order, the parts its keys ask for, two numbers (x, y) each:

    s_t            the state (s1, s2) of Eqs. (7)-(8)      always (the paper's whole state)
    a_t-1 / Max    the command flown before it             td3.observe_command
    s_t-1          the state seen one step before          td3.observe_previous_state
    PD(s_t) / Max  the residual's base command for s_t     td3.observe_base_command
    I_t            leak I_t-1 + s_t T                      td3.observe_integral (the leak)

td3.frame_stack stacks the last frames oldest first, zeros before the first (SB3's
VecFrameStack in training, `TD3Controller` in rollouts). The history restarts at a reset and
after a loss, where training starts a new episode: s_t-1 is then s_t (the drone at rest, as
PD's derivative restarts) and I_t-1 zero. The state enters as the float32 the actor reads, so
a float64 state gives the frame its float32 observation gives.

With td3.privileged_critic the training observation has one more block after the stacked frames,
the critics' alone (`control.asymmetric`): no frame here holds it, and the actor never reads it.
"""

from __future__ import annotations

import numpy as np

from vtd3.config import TD3Params

PARTS = ("state", "command", "previous_state", "base_command", "integral")

# s1 is the box centre's offset in half image widths, so it lies in [-1, 1]; s2 >= -1 because a
# seen box has a positive area, and it has no upper bound (a close car).
STATE_LOW = np.array([-1.0, -1.0], np.float32)
STATE_HIGH = np.array([1.0, np.inf], np.float32)


def frame_parts(params: TD3Params) -> tuple[str, ...]:
    """The parts of one frame that `params` (cfg.td3) asks for, in their order."""
    asked = {"state": True, "command": params.observe_command,
             "previous_state": params.observe_previous_state,
             "base_command": params.observe_base_command,
             "integral": params.observe_integral is not None}
    return tuple(part for part in PARTS if asked[part])


def observation_size(params: TD3Params) -> int:
    """How many numbers the actor sees: td3.frame_stack frames of two per part."""
    return 2 * len(frame_parts(params)) * params.frame_stack


def _dims(params: TD3Params, parts: tuple[str, ...], frames: range) -> list[int]:
    layout = frame_parts(params)
    size = 2 * len(layout)
    return [k * size + 2 * layout.index(part) + i
            for k in frames for part in parts if part in layout for i in (0, 1)]


def observed_state_dims(params: TD3Params) -> list[int]:
    """Where the box's readings sit in the stacked observation: (s1, s2) of s_t, and of s_t-1
    where it is observed, in every frame; the entries CAPS' spatial noise perturbs."""
    return _dims(params, ("state", "previous_state"), range(params.frame_stack))


def base_command_dims(params: TD3Params) -> list[int]:
    """Where PD's command for the current state sits in the stacked observation: in the last
    frame (td3.observe_base_command)."""
    return _dims(params, ("base_command",), range(params.frame_stack - 1, params.frame_stack))


class Observer:
    """One frame of the actor's observation from the history fed to it (the module doc).

    `see` takes the next state seen, `unseen` a step without one, `restart` forgets the
    history, `settle` makes it that of a drone hovering at a state. `period_s` (the control
    period) is the T of the integral, needed where td3.observe_integral is set.
    """

    def __init__(self, params: TD3Params, max_speed: float, period_s: float | None = None
                 ) -> None:
        self.parts = frame_parts(params)
        self.size = 2 * len(self.parts)
        self.max_speed = max_speed
        self.leak = params.observe_integral
        if self.leak is not None and period_s is None:
            raise ValueError("td3.observe_integral integrates the state over the control "
                             "period: pass period_s=cfg.sim.control_period_s")
        self.period = period_s
        self.restart()

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of a frame: the state's for s_t and s_t-1, [-1, 1] for commands (PD's
        is clipped to Max too), and for I_t the state's times T / (1 - leak), the most a
        geometric sum of states can reach."""
        unit = np.ones(2, np.float32)
        low = {"state": STATE_LOW, "command": -unit, "previous_state": STATE_LOW,
               "base_command": -unit}
        high = {"state": STATE_HIGH, "command": unit, "previous_state": STATE_HIGH,
                "base_command": unit}
        if self.leak is not None:
            reach = self.period / (1.0 - self.leak)
            low["integral"], high["integral"] = STATE_LOW * reach, STATE_HIGH * reach
        return (np.concatenate([low[p] for p in self.parts]).astype(np.float32),
                np.concatenate([high[p] for p in self.parts]).astype(np.float32))

    def restart(self) -> None:
        """A new episode, or the car found again after a loss: no state seen before."""
        self._previous: np.ndarray | None = None
        self._integral = np.zeros(2)
        self._frame = np.zeros(self.size, np.float32)

    def see(self, state: tuple[float, float] | np.ndarray, command: np.ndarray,
            base: np.ndarray | None = None) -> np.ndarray:
        """The frame of `state`, seen after `command` (m/s) flew; `base` is PD's command (m/s)
        for `state`, needed where td3.observe_base_command is set."""
        s = np.asarray(state, np.float32).astype(float)
        values = {"state": s, "command": np.asarray(command, dtype=float) / self.max_speed,
                  "previous_state": s if self._previous is None else self._previous}
        self._previous = s
        if "base_command" in self.parts:
            if base is None:
                raise ValueError("td3.observe_base_command observes PD's command for the "
                                 "state: pass it as `base`")
            values["base_command"] = np.asarray(base, dtype=float) / self.max_speed
        if self.leak is not None:
            self._integral = self.leak * self._integral + s * self.period
            values["integral"] = self._integral
        self._frame = np.concatenate([values[p] for p in self.parts]).astype(np.float32)
        return self._frame.copy()

    def unseen(self, command: np.ndarray) -> np.ndarray:
        """The frame after `command` (m/s) flew and no state came (a loss): the last frame with
        that command in it. Training's terminal observation of a lost car, which the done flag
        keeps out of every target; the history is left as it was."""
        frame = self._frame.copy()
        if "command" in self.parts:
            at = 2 * self.parts.index("command")
            frame[at:at + 2] = np.asarray(command, dtype=float) / self.max_speed
        return frame

    def settle(self, state: tuple[float, float], base: np.ndarray | None = None) -> np.ndarray:
        """The frame of a drone that has hovered at `state`: no command, s_t-1 = s_t and I_t at
        its fixed point s_t T / (1 - leak); a following `see(state, 0, base)` repeats it (to
        rounding). `base` is PD's command for `state`, as for `see`."""
        s = np.asarray(state, np.float32).astype(float)
        self._previous = s
        if self.leak is not None:
            self._integral = s * self.period / (1.0 - self.leak)
        return self.see(state, np.zeros(2), base)
