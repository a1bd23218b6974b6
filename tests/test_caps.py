"""CAPS (Mysore et al. 2021) in the TD3 actor loss: smoother actions on a fixed batch."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import TD3

from vtd3.control.caps import CapsTD3


class StateEnv(gym.Env):
    """Only the spaces of the tracking env (s1, s2, previous command): CAPS is tested on a
    replay buffer filled here, never by stepping."""

    observation_space = gym.spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(4, np.float32), {}

    def step(self, action):
        return np.zeros(4, np.float32), 0.0, False, False, {}


def fill(model: TD3, n: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """A fixed batch of successive states with a noisy reward, the same for every model."""
    rng = np.random.default_rng(0)
    obs = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
    nxt = np.clip(obs + rng.normal(0, 0.05, (n, 4)), -1, 1).astype(np.float32)
    actions = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
    # A reward with a rough optimum: the critic's ridges make the plain actor rough too.
    rewards = (np.sin(8 * obs[:, 0]) * actions[:, 0] + np.cos(8 * obs[:, 1]) * actions[:, 1]
               + rng.normal(0, 0.1, n)).astype(np.float32)
    dones = np.zeros(n, np.float32)
    dones[::97] = 1.0  # some transitions end an episode: their pairs are masked out
    for i in range(n):
        model.replay_buffer.add(obs[i:i + 1], nxt[i:i + 1], actions[i:i + 1], rewards[i:i + 1],
                                dones[i:i + 1], [{}])
    return obs, nxt


def actor_step(model: TD3, obs: np.ndarray, nxt: np.ndarray) -> float:
    with torch.no_grad():
        a = model.actor(torch.from_numpy(obs))
        b = model.actor(torch.from_numpy(nxt))
    return float(torch.linalg.vector_norm(a - b, dim=1).mean())


def trained(caps: float) -> tuple[float, float]:
    torch.set_num_threads(1)  # nets this small gain nothing from a second, busy core
    kwargs = {"learning_rate": 1e-3, "batch_size": 64, "seed": 3, "device": "cpu",
              "policy_kwargs": {"net_arch": [64, 64]}}
    model = CapsTD3("MlpPolicy", StateEnv(), caps_temporal=caps, caps_spatial=caps,
                    caps_sigma=(0.05, 0.05), state_dims=(0, 1), **kwargs)
    from stable_baselines3.common.logger import Logger

    model.set_logger(Logger(folder=None, output_formats=[]))
    obs, nxt = fill(model)
    model.train(gradient_steps=400, batch_size=64)
    with torch.no_grad():
        noisy = torch.from_numpy(obs) + torch.randn(obs.shape) * model.caps_noise_std
        spatial = float(torch.linalg.vector_norm(
            model.actor(torch.from_numpy(obs)) - model.actor(noisy), dim=1).mean())
    return actor_step(model, obs, nxt), spatial


def test_caps_lowers_the_action_change_between_successive_and_noisy_states():
    torch.manual_seed(0)
    plain_temporal, plain_spatial = trained(caps=0.0)
    torch.manual_seed(0)
    smooth_temporal, smooth_spatial = trained(caps=1.0)
    assert smooth_temporal < 0.7 * plain_temporal
    assert smooth_spatial < 0.7 * plain_spatial


def test_spatial_noise_touches_the_state_and_not_the_previous_command():
    model = CapsTD3("MlpPolicy", StateEnv(), caps_spatial=1.0, caps_sigma=(0.01, 0.03),
                    state_dims=(0, 1), device="cpu", seed=0)
    np.testing.assert_allclose(model.caps_noise_std.numpy(), [0.01, 0.03, 0.0, 0.0])


def test_temporal_pairs_that_end_an_episode_are_masked():
    model = CapsTD3("MlpPolicy", StateEnv(), caps_temporal=1.0, device="cpu", seed=0)
    obs = torch.zeros((4, 4))
    nxt = torch.zeros((4, 4))
    nxt[0] = 1.0  # only this pair differs, and it ends an episode
    dones = torch.tensor([[1.0], [0.0], [0.0], [0.0]])
    temporal, _ = model.smoothness(obs, nxt, dones)
    assert float(temporal) == 0.0
    temporal, _ = model.smoothness(obs, nxt, torch.zeros((4, 1)))
    assert float(temporal) > 0.0
