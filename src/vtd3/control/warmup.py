"""Stage 1 flown by the PD baseline (td3.warmup: pd): demonstrations in TD3's replay buffer.

The paper fills stage 1 with uniformly random actions. A critic trained from those, and then
from its own policy with a noise that decays within a thousand steps, has seen few of the
actions a tracking controller takes on the states where it tracks. On variant G's policies
(`benchmarks/training_env_return.py --branches`, numbers in the README) flying PD's command
once, then the policy, gains a little, while the critic ranks it well below the policy's own:
the actor's greedy step does not move toward PD's law although PD's flights return more.
With `warmup: pd` the PD baseline flies stage 1, with the stage-2 noise's initial std added
(`StagedGaussianNoise`), so the critic starts from the states a tracking flight visits and the
actions around PD's there, as DDPGfD seeds its buffer with demonstrations (Vecerik et al.,
2017). Stages 2 and 3 are the paper's.

Two parts: `PDDemonstrator`, a wrapper of the training env that flies a shadow PD on the same
states and offers its command as an action (`demonstration`), and `PDWarmup`, a mixin for SB3's
TD3 (and `CapsTD3`) whose stage-1 action is that demonstration instead of a uniform sample.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3 import TD3
from stable_baselines3.common.noise import ActionNoise

from vtd3.config import Config
from vtd3.control.caps import CapsTD3
from vtd3.control.pd import PDController
from vtd3.env import action_for_command


class PDDemonstrator(gym.Wrapper):
    """The training env with a PD controller that watches every state it returns.

    `demonstration()` is the action in [-1, 1]^2 that flies PD's command for the current state
    (after the command last flown, which matters with td3.action: increment). The PD sees each
    state once, so its derivative is the backward difference of the states the env returned,
    as in a rollout; it restarts at every reset.
    """

    def __init__(self, env: gym.Env, cfg: Config) -> None:
        super().__init__(env)
        self.pd = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
        self.max_speed = cfg.sim.max_speed
        self.params = cfg.td3
        self._pd_command = np.zeros(2)
        self._flown = np.zeros(2)

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        state, info = self.env.reset(**kwargs)
        self.pd.reset()
        self._flown = np.zeros(2)  # the drone hovers at the start
        self._pd_command = self.pd.act(tuple(map(float, state)))
        return state, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        state, reward, terminated, truncated, info = self.env.step(action)
        self._flown = np.asarray(info["command"], dtype=float)
        if not terminated:  # a loss ends the episode: the next state comes from a reset
            self._pd_command = self.pd.act(tuple(map(float, state)))
        return state, reward, terminated, truncated, info

    def demonstration(self) -> np.ndarray:
        return action_for_command(self._pd_command, self._flown, self.max_speed,
                                  self.params).astype(np.float32)


class PDWarmup:
    """Mixin for an SB3 off-policy algorithm on a `PDDemonstrator` env with actions in [-1, 1]:
    before learning_starts the action is the env's demonstration plus the action noise, not a
    uniform sample; afterwards SB3's own choice."""

    def _sample_action(self, learning_starts: int, action_noise: ActionNoise | None = None,
                       n_envs: int = 1) -> tuple[np.ndarray, np.ndarray]:
        if self.num_timesteps >= learning_starts:
            return super()._sample_action(learning_starts, action_noise, n_envs)
        action = np.array(self.env.env_method("demonstration"))
        if action_noise is not None:
            action = np.clip(action + action_noise(), -1.0, 1.0)
        return action, action  # the action space is [-1, 1]^2: scaled and flown agree


class PDWarmupTD3(PDWarmup, TD3):
    """SB3's TD3 with the PD baseline flying stage 1."""


class PDWarmupCapsTD3(PDWarmup, CapsTD3):
    """`CapsTD3` with the PD baseline flying stage 1."""
