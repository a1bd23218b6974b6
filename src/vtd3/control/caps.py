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
The spatial noise touches the box's readings in the observation only, (s1, s2) and, where it
is observed, the previous state, of every stacked frame: not the previous command, PD's command
or the integral the actor may also see, which are no sensor readings of this frame.

With td3.caps_on command (td3.action residual) the temporal term is on the command that flies,
in units of Max, c(s) = clip(b(s) + max_residual pi(s), -1, 1), b(s) PD's command for the state
as the observation holds it (td3.observe_base_command), instead of on pi(s): PD's own change
between two states then costs the actor unless its correction cancels it.

`train` is SB3's TD3 update (clipped double-Q critics with target policy smoothing, a delayed
actor step and Polyak-averaged targets), its text mirrored with the two terms added to the actor
loss. With both lambdas zero it is SB3's TD3 unchanged.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch as th
from stable_baselines3 import TD3
from stable_baselines3.common.utils import polyak_update
from torch.nn import functional as F  # noqa: N812 (SB3's names: train() is SB3's text)


class CapsTD3(TD3):
    """SB3 TD3 with the CAPS temporal and spatial smoothness terms in the actor loss."""

    def __init__(self, *args: Any, caps_temporal: float = 0.0, caps_spatial: float = 0.0,
                 caps_sigma: Sequence[float] = (0.0, 0.0), state_dims: Sequence[int] = (0, 1),
                 caps_on_command: tuple[Sequence[int], float] | None = None,
                 **kwargs: Any) -> None:
        """`state_dims`: the entries the spatial noise perturbs. `caps_on_command`: where PD's
        command sits in the observation and max_residual, given to smooth the command that
        flies (td3.caps_on command) instead of the actor's output."""
        super().__init__(*args, **kwargs)
        self.caps_temporal = caps_temporal
        self.caps_spatial = caps_spatial
        self.caps_on_command = caps_on_command
        # The std of the spatial noise on each observation entry: sigma on the box's readings
        # (state_dims, s1 and s2 in turn), zero on every other entry.
        sigma = np.zeros(self.observation_space.shape[0], np.float32)
        for k, dim in enumerate(state_dims):
            sigma[dim] = caps_sigma[k % 2]
        self.caps_noise_std = th.as_tensor(sigma)

    def smoothness(self, observations: th.Tensor, next_observations: th.Tensor,
                   dones: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """(L_T, L_S) of the current actor on one batch."""
        actions = self.actor(observations)
        next_actions = self.actor(next_observations)
        if self.caps_on_command is None:
            change = actions - next_actions
        else:
            change = self.flown(observations, actions) - self.flown(next_observations,
                                                                    next_actions)
        keep = 1.0 - dones.view(-1)
        step = th.linalg.vector_norm(change, dim=1)
        temporal = (step * keep).sum() / keep.sum().clamp(min=1.0)
        # The std stays a CPU tensor, so that a model saved from a GPU loads on any host.
        std = self.caps_noise_std.to(observations.device)
        noisy = observations + th.randn_like(observations) * std
        spatial = th.linalg.vector_norm(actions - self.actor(noisy), dim=1).mean()
        return temporal, spatial

    def flown(self, observations: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """The command (in units of Max) that the actor's `actions` fly on `observations`: PD's
        observed command plus the correction, clipped as `command_from_action` clips it."""
        base_dims, max_residual = self.caps_on_command
        return (observations[:, list(base_dims)] + max_residual * actions).clamp(-1.0, 1.0)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """SB3's `TD3.train` statement for statement, plus the CAPS terms in the actor loss: SB3
        has no hook into that loss. tests/test_caps.py checks that this is the installed SB3's
        train() but for the CAPS `if`, and that SB3's train() is the one reviewed here."""
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])

        actor_losses, critic_losses = [], []
        for _ in range(gradient_steps):
            self._n_updates += 1
            replay_data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            discounts = replay_data.discounts if replay_data.discounts is not None else self.gamma

            with th.no_grad():
                noise = replay_data.actions.clone().data.normal_(0, self.target_policy_noise)
                noise = noise.clamp(-self.target_noise_clip, self.target_noise_clip)
                next_actions = (self.actor_target(replay_data.next_observations) + noise).clamp(
                    -1, 1)
                next_q_values = th.cat(self.critic_target(replay_data.next_observations,
                                                          next_actions), dim=1)
                next_q_values, _ = th.min(next_q_values, dim=1, keepdim=True)
                target_q_values = (replay_data.rewards
                                   + (1 - replay_data.dones) * discounts * next_q_values)

            current_q_values = self.critic(replay_data.observations, replay_data.actions)
            critic_loss = sum(F.mse_loss(current_q, target_q_values)
                              for current_q in current_q_values)
            assert isinstance(critic_loss, th.Tensor)
            critic_losses.append(critic_loss.item())

            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()

            if self._n_updates % self.policy_delay == 0:
                actor_loss = -self.critic.q1_forward(replay_data.observations,
                                                     self.actor(replay_data.observations)).mean()
                if self.caps_temporal > 0 or self.caps_spatial > 0:
                    temporal, spatial = self.smoothness(replay_data.observations,
                                                        replay_data.next_observations,
                                                        replay_data.dones)
                    actor_loss = actor_loss + self.caps_temporal * temporal + (
                        self.caps_spatial * spatial)
                actor_losses.append(actor_loss.item())

                self.actor.optimizer.zero_grad()
                actor_loss.backward()
                self.actor.optimizer.step()

                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                polyak_update(self.actor.parameters(), self.actor_target.parameters(), self.tau)
                polyak_update(self.critic_batch_norm_stats, self.critic_batch_norm_stats_target,
                              1.0)
                polyak_update(self.actor_batch_norm_stats, self.actor_batch_norm_stats_target,
                              1.0)

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if len(actor_losses) > 0:
            self.logger.record("train/actor_loss", np.mean(actor_losses))
        self.logger.record("train/critic_loss", np.mean(critic_losses))
