"""The trained TD3 policy as a controller, and the action space it shares with training.

The actor's tanh output in [-1, 1]^2 becomes a velocity setpoint in one of three ways
(td3.action): scaled to +-Max_action (absolute, the paper's), as the change of the last command
(increment, the velocity form), or as a correction of the PD baseline's command for the same
state (residual): `command_from_action`. The training env (`vtd3.rl.env`) flies its actions
through the same function, so a policy flies in rollouts exactly as it was trained.

What the actor sees is the paper's state (s1, s2) and the parts td3.observe_* append, one
frame that `control.observation.Observer` builds, the last few of those stacked
(td3.frame_stack); `TD3Controller` builds the vector that training's wrappers built
(`vtd3.rl.training`), with the same `Observer` fed the same history. A policy trained with
td3.privileged_critic flies from that vector too: its actor drops the critics' block
(`control.asymmetric`), which a rollout fills with zeros.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from stable_baselines3 import TD3

from vtd3.config import Config, TD3Params
from vtd3.control.asymmetric import PRIVILEGED_SIZE
from vtd3.control.observation import Observer, frame_parts, observation_size
from vtd3.control.pd import PDController


class ModelFileError(RuntimeError):
    """A TD3 model file is missing, cannot be read, or observes another layout than the config
    asks for; the message names the file."""


def residual_base(cfg: Config) -> PDController | None:
    """The PD baseline whose command a td3.action residual corrects (the pd section's gains,
    its derivative over the control period), or None for the other action modes. Training env
    and rollout controller each own one and feed it the states their actor sees, so the base
    is PD's rollout command for those states."""
    if cfg.td3.action != "residual":
        return None
    return PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)


def _base_command(base: np.ndarray | None) -> np.ndarray:
    if base is None:
        raise ValueError("td3.action residual corrects the PD baseline's command: pass it as "
                         "`base` (residual_base)")
    return np.asarray(base, dtype=float)


def command_from_action(action: np.ndarray, previous: np.ndarray, max_speed: float,
                        params: TD3Params, base: np.ndarray | None = None) -> np.ndarray:
    """The velocity setpoint (vx, vy) in m/s that the actor's output in [-1, 1]^2 asks for:
    the output times Max (td3.action absolute, the paper's), the previous command changed by
    the output times max_increment Max (increment, the velocity form), or PD's command for this
    state, `base`, corrected by the output times max_residual Max (residual); the last two kept
    within +-Max."""
    u = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
    if params.action == "increment":
        step = u * params.max_increment * max_speed
        return np.clip(np.asarray(previous, dtype=float) + step, -max_speed, max_speed)
    if params.action == "residual":
        correction = u * params.max_residual * max_speed
        return np.clip(_base_command(base) + correction, -max_speed, max_speed)
    return u * max_speed


def action_for_command(command: np.ndarray, previous: np.ndarray, max_speed: float,
                       params: TD3Params, base: np.ndarray | None = None) -> np.ndarray:
    """The actor's output in [-1, 1]^2 that flies `command` (m/s) after `previous` (and, for
    residual, over PD's `base`): the inverse of `command_from_action`, clipped to what one
    action can ask for."""
    command = np.asarray(command, dtype=float)
    if params.action == "increment":
        u = (command - np.asarray(previous, dtype=float)) / (params.max_increment * max_speed)
    elif params.action == "residual":
        u = (command - _base_command(base)) / (params.max_residual * max_speed)
    else:
        u = command / max_speed
    return np.clip(u, -1.0, 1.0)


def load_model(path: str | os.PathLike[str], device: str = "cpu") -> TD3:
    """Load a saved TD3 policy onto torch `device`; a missing or unreadable file raises
    ModelFileError."""
    path = Path(path)
    if not path.is_file():
        raise ModelFileError(f"TD3 model file {path} does not exist")
    try:
        return TD3.load(path, device=device)
    except Exception as err:  # zipfile, pickle and torch each raise their own kind
        raise ModelFileError(
            f"TD3 model file {path} is not a readable stable-baselines3 model: {err}"
        ) from err


class TD3Controller:
    """(s1, s2) -> (vx, vy) with the trained actor, deterministically (no exploration noise).

    The actor sees what it saw in training (`params` = cfg.td3): the frame `Observer` builds
    from the states seen, the commands flown and PD's command for each state (`base`'s), the
    last `frame_stack` of those oldest first and zeros before the first (VecFrameStack's
    layout), then, for a policy trained with td3.privileged_critic, zeros where its critics saw
    the privileged block (its actor drops them; no rollout knows the truth). After a loss the
    stack and the history restart as at an episode start, since training ends an episode
    there. When perception reports no target, `lost_target` decides as for the PD baseline:
    `hover` commands zero velocity, `hold` keeps the last command.
    With td3.action residual the actor corrects `base`, the PD baseline
    (`env.residual_base`), which sees every state the actor sees, as in training. `period_s`
    is the control period, which td3.observe_integral integrates over. The actor runs on
    torch `device`.
    """

    def __init__(self, model_path: str | os.PathLike[str], max_speed: float,
                 params: TD3Params, base: PDController | None = None,
                 device: str = "cpu", period_s: float | None = None) -> None:
        if params.action == "residual" and base is None:
            raise ValueError("td3.action residual corrects the PD baseline's command: pass "
                             "base=env.residual_base(cfg)")
        self.base = base
        self.model = load_model(model_path, device)
        self.max_speed = max_speed
        self.params = params
        self.lost_target = params.lost_target
        self.observer = Observer(params, max_speed, period_s)
        self._unknown = np.zeros(PRIVILEGED_SIZE if params.privileged_critic else 0, np.float32)
        size = observation_size(params)
        if self.model.observation_space.shape != (size + self._unknown.size,):
            raise ModelFileError(
                f"TD3 model file {model_path} observes {self.model.observation_space.shape[0]} "
                f"numbers, but td3.frame_stack={params.frame_stack} frames of "
                f"({', '.join(frame_parts(params))}) make {size} and "
                f"td3.privileged_critic={params.privileged_critic} adds {self._unknown.size} "
                f"(td3.observe_command={params.observe_command}, observe_previous_state="
                f"{params.observe_previous_state}, observe_base_command="
                f"{params.observe_base_command}, observe_integral={params.observe_integral}): "
                "it was trained with other settings"
            )
        self.reset()

    def reset(self, at: tuple[float, float] | None = None) -> None:
        """A fresh flight: no command yet, and a stack of zeros; or, with `at`, a stack of
        the frame of a drone that has hovered at that state (`Observer.settle`: the policy
        map's steady point, where a zero history would read as a jump of the state)."""
        self._last = np.zeros(2)
        self._stack = np.zeros(observation_size(self.params), dtype=np.float32)
        self.observer.restart()
        if self.base is not None:
            self.base.reset()
        if at is not None:
            # PD's first command at `at`, the one the next act(at) flies from the fresh PD too.
            base = None
            if self.base is not None:
                base = self.base.act(at)
                self.base.reset()
            self._stack[:] = np.tile(self.observer.settle(at, base), self.params.frame_stack)

    @property
    def observation(self) -> np.ndarray:
        """What the actor saw on the last `act`: the vector its critic scores too, but for the
        privileged block a td3.privileged_critic's critics also read, which no rollout knows."""
        return self._stack.copy()

    def flew(self, command: np.ndarray) -> None:
        """`command` (m/s) was flown instead of the last `act`'s (a diagnostic overrode it):
        the next observation holds the command flown, as in training."""
        self._last = np.asarray(command, dtype=float).copy()

    def act(self, state: tuple[float, float] | None) -> np.ndarray:
        if state is None:
            self._stack[:] = 0.0
            self.observer.restart()
            if self.base is not None:
                self.base.act(None)  # its derivative restarts after the loss
            if self.lost_target == "hover":
                self._last = np.zeros(2)
            return self._last.copy()
        base = None if self.base is None else self.base.act(state)
        size = self.observer.size
        self._stack = np.roll(self._stack, -size)
        self._stack[-size:] = self.observer.see(state, self._last, base)
        action, _ = self.model.predict(np.concatenate([self._stack, self._unknown]),
                                       deterministic=True)
        self._last = command_from_action(action, self._last, self.max_speed, self.params, base)
        return self._last.copy()
