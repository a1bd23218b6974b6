"""The PD baseline in TD3's behaviour policy: stage 1 (td3.warmup: pd) and a share of the later
steps (td3.pd_share), so that PD's actions land in the replay buffer.

The paper fills stage 1 with uniformly random actions. A critic trained from those, and then
from its own policy with a noise that decays within a thousand steps, has seen few of the
actions a tracking controller takes on the states where it tracks. On variant G's policies
(`python -m research.training_env_return --branches`, numbers in docs/td3.md) flying PD's command
once, then the policy, gains a little, while the critic ranks it well below the policy's own:
the actor's greedy step does not move toward PD's law although PD's flights return more.
With `warmup: pd` the PD baseline flies stage 1, with the stage-2 noise's initial std added
(`StagedGaussianNoise`), so the critic starts from the states a tracking flight visits and the
actions around PD's there, as DDPGfD seeds its buffer with demonstrations (Vecerik et al.,
2017). Stages 2 and 3 are the paper's.

That warmup did not help (variant J in docs/td3.md): its critics still rank PD's action below
their policy's on the states the policy reaches, which lag more than PD's. With `pd_share` p,
each step of stages 2 and 3 flies PD's command (plus that step's noise) with probability p and
the policy's otherwise, so the buffer keeps PD's action on the policy's own states, one step
before the policy flies on: the branch `training_env_return.py --branches` measures, learnt
by the critic instead of guessed.

Two parts: `PDDemonstrator`, a wrapper of the training env that flies a shadow PD on the same
states and offers its command as an action (`demonstration`), and `PDGuided`, a mixin for SB3's
TD3 (and `CapsTD3`) whose action is that demonstration in stage 1 (instead of a uniform sample)
and on a `pd_share` of the later steps.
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
from vtd3.control.td3 import action_for_command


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
        # With td3.action residual the env's base is this PD on the same states: its action is 0.
        return action_for_command(self._pd_command, self._flown, self.max_speed,
                                  self.params, base=self._pd_command).astype(np.float32)


class PDGuided:
    """Mixin for an SB3 off-policy algorithm on a `PDDemonstrator` env with actions in [-1, 1].

    Before learning_starts the action is the env's demonstration plus the action noise where
    `warmup` is true, else SB3's uniform sample; afterwards the demonstration plus the noise on
    a `pd_share` of the steps, drawn from `share_rng`, else SB3's own choice (the policy's).
    `guide` sets the three after construction.
    """

    warmup: bool = False
    pd_share: float = 0.0
    share_rng: np.random.Generator | None = None

    def guide(self, warmup: bool, pd_share: float, share_rng: np.random.Generator) -> None:
        self.warmup, self.pd_share, self.share_rng = warmup, pd_share, share_rng

    def _sample_action(self, learning_starts: int, action_noise: ActionNoise | None = None,
                       n_envs: int = 1) -> tuple[np.ndarray, np.ndarray]:
        if self.num_timesteps < learning_starts:
            pd_flies = self.warmup
        else:  # one draw a step, whoever flies, so the share's draws do not depend on the noise
            pd_flies = self.pd_share > 0 and self.share_rng.random() < self.pd_share
        if not pd_flies:
            return super()._sample_action(learning_starts, action_noise, n_envs)
        action = np.array(self.env.env_method("demonstration"))
        if action_noise is not None:
            action = np.clip(action + action_noise(), -1.0, 1.0)
        return action, action  # the action space is [-1, 1]^2: scaled and flown agree


class PDGuidedTD3(PDGuided, TD3):
    """SB3's TD3 with the PD baseline in its behaviour policy."""


class PDGuidedCapsTD3(PDGuided, CapsTD3):
    """`CapsTD3` with the PD baseline in its behaviour policy."""
