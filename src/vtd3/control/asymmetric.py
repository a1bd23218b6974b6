"""Critics that see what the actor cannot: asymmetric actor-critic (Pinto et al., 2018).

In training the simulator knows where the car is. With td3.privileged_critic TD3's two critics
(and their targets) score each state from that truth as well as from the actor's observation,
while the actor still sees the box alone. The truth travels at the end of the training
observation, after the actor's stacked frames, as one block of the step's end, where the state
is seen (not stacked):

    (x_car - x_drone) / D          the lateral offset Xdif measures        clipped to [-1, 1]
    (y_car - y_drone - D) / D      the error to the following distance D   clipped to [-1, 1]
                                   that Ydif measures
    (v_car - v_drone) / Max        the car's velocity relative to the      clipped to [-2, 2]
                                   drone, (x, y)

D = sim.desired_distance, Max = sim.max_speed. The offsets are what the metrics and the
privileged reward price, clipped where Rx and Ry clip them; the relative velocity is their rate,
which the box shows only through noisy differences and a lag. Two speeds of at most Max each
differ by at most 2 Max on an axis (the config check keeps training's cars under Max).

`AsymmetricTD3Policy` is SB3's TD3 policy whose actor and actor target read the observation
through `ActorView`, which keeps the actor's leading entries and drops the block: the actor's
network is a box-only policy's, and no privileged value reaches it. The critics keep SB3's own
extractor of the whole vector (SB3's TD3 gives actor and critics extractors of their own). A
rollout knows no privileged state: `TD3Controller` fills the block with zeros, which the view
drops.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.td3.policies import Actor, TD3Policy

PRIVILEGED_SIZE = 4
PRIVILEGED_LOW = np.array([-1.0, -1.0, -2.0, -2.0], np.float32)
PRIVILEGED_HIGH = -PRIVILEGED_LOW


def privileged_state(gap: tuple[float, float], relative_velocity: tuple[float, float],
                     desired_distance: float, max_speed: float) -> np.ndarray:
    """The block the critics see (the module doc) from the car's position minus the drone's,
    `gap` (m), and the car's velocity minus the drone's, `relative_velocity` (m/s)."""
    offsets = (np.asarray(gap, dtype=float) - [0.0, desired_distance]) / desired_distance
    velocity = np.asarray(relative_velocity, dtype=float) / max_speed
    return np.clip(np.concatenate([offsets, velocity]), PRIVILEGED_LOW,
                   PRIVILEGED_HIGH).astype(np.float32)


class ActorView(BaseFeaturesExtractor):
    """The actor's features: the first `actor_dims` entries of the observation, the ones a
    rollout builds; the privileged block after them never enters the actor."""

    def __init__(self, observation_space: gym.spaces.Box, actor_dims: int) -> None:
        super().__init__(observation_space, features_dim=actor_dims)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return observations[:, :self.features_dim]


class AsymmetricTD3Policy(TD3Policy):
    """SB3's TD3 policy with the actor (and its target) on `ActorView` of the first
    `actor_dims` entries; the critics see the whole observation."""

    def __init__(self, *args: Any, actor_dims: int, **kwargs: Any) -> None:
        self.actor_dims = actor_dims
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor: BaseFeaturesExtractor | None = None) -> Actor:
        return super().make_actor(ActorView(self.observation_space, self.actor_dims))

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {**super()._get_constructor_parameters(), "actor_dims": self.actor_dims}
