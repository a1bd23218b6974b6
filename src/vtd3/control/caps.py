"""CAPS: TD3 whose actor is regularised toward smooth actions (Mysore et al., ICRA 2021).

The TD3 actor maximises Q alone, and nothing stops it from answering two nearly equal states
with very different commands: in our rollouts the command chattered with period two. CAPS adds
two terms to the actor loss:

    L_pi = -Q1(s, pi(s)) + lambda_T L_T + lambda_S L_S
    L_T  = mean over pairs of |pi(s_t) - pi(s_t+1)|     temporal: successive states
    L_S  = mean of |pi(s) - pi(s + eps)|, eps ~ N(0, sigma) on (s1, s2)   spatial: noisy boxes

(|.| the Euclidean norm, as in the CAPS paper). A temporal pair is only a pair within one
episode: SB3's replay buffer stores each transition's own successor (on a truncation the real
last observation, never the next reset's), and transitions that end in a loss (`dones`) are
masked out, because their successor is the stale last state, not a state the policy acted in.
The spatial noise touches the (s1, s2) entries of the observation only (of every stacked frame),
not the previous command the actor also sees, which has no sensor noise.

`train` is TD3's update (clipped double-Q critics with target policy smoothing, a delayed actor
step and Polyak-averaged targets, as SB3's TD3 does it) with the two terms in the actor loss.
With both lambdas zero it is SB3's TD3 unchanged.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from stable_baselines3 import TD3
from stable_baselines3.common.utils import polyak_update
from torch.nn.functional import mse_loss


class CapsTD3(TD3):
    """SB3 TD3 with the CAPS temporal and spatial smoothness terms in the actor loss."""

    def __init__(self, *args: Any, caps_temporal: float = 0.0, caps_spatial: float = 0.0,
                 caps_sigma: Sequence[float] = (0.0, 0.0), state_dims: Sequence[int] = (0, 1),
                 **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.caps_temporal = caps_temporal
        self.caps_spatial = caps_spatial
        # The std of the spatial noise on each observation entry: sigma on the state entries
        # (s1, s2 of every stacked frame), zero on the previous command's.
        sigma = np.zeros(self.observation_space.shape[0], np.float32)
        for k, dim in enumerate(state_dims):
            sigma[dim] = caps_sigma[k % 2]
        self.caps_noise_std = torch.as_tensor(sigma)

    def smoothness(self, observations: torch.Tensor, next_observations: torch.Tensor,
                   dones: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(L_T, L_S) of the current actor on one batch."""
        actions = self.actor(observations)
        keep = 1.0 - dones.view(-1)
        step = torch.linalg.vector_norm(actions - self.actor(next_observations), dim=1)
        temporal = (step * keep).sum() / keep.sum().clamp(min=1.0)
        noisy = observations + torch.randn_like(observations) * self.caps_noise_std
        spatial = torch.linalg.vector_norm(actions - self.actor(noisy), dim=1).mean()
        return temporal, spatial

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        actor_losses, critic_losses = [], []
        for _ in range(gradient_steps):
            self._n_updates += 1
            batch = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            with torch.no_grad():
                smoothing = (torch.randn_like(batch.actions) * self.target_policy_noise).clamp(
                    -self.target_noise_clip, self.target_noise_clip)
                next_actions = (self.actor_target(batch.next_observations) + smoothing).clamp(
                    -1, 1)
                next_q = torch.cat(self.critic_target(batch.next_observations, next_actions),
                                   dim=1).min(dim=1, keepdim=True).values
                discount = self.gamma if batch.discounts is None else batch.discounts
                target_q = batch.rewards + (1 - batch.dones) * discount * next_q
            critic_loss = sum(mse_loss(q, target_q)
                              for q in self.critic(batch.observations, batch.actions))
            critic_losses.append(critic_loss.item())
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()

            if self._n_updates % self.policy_delay != 0:
                continue
            actor_loss = -self.critic.q1_forward(batch.observations,
                                                 self.actor(batch.observations)).mean()
            if self.caps_temporal > 0 or self.caps_spatial > 0:
                temporal, spatial = self.smoothness(batch.observations, batch.next_observations,
                                                    batch.dones)
                actor_loss = actor_loss + self.caps_temporal * temporal + (
                    self.caps_spatial * spatial)
            actor_losses.append(actor_loss.item())
            self.actor.optimizer.zero_grad()
            actor_loss.backward()
            self.actor.optimizer.step()
            polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
            polyak_update(self.actor.parameters(), self.actor_target.parameters(), self.tau)
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if actor_losses:
            self.logger.record("train/actor_loss", np.mean(actor_losses))
        self.logger.record("train/critic_loss", np.mean(critic_losses))
