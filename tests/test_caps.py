"""CAPS (Mysore et al. 2021) in the TD3 actor loss: smoother actions on a fixed batch, and
CapsTD3.train kept SB3's TD3.train but for the CAPS terms."""

from __future__ import annotations

import ast
import difflib
import hashlib
import inspect
import textwrap

import gymnasium as gym
import numpy as np
import stable_baselines3
import torch
from stable_baselines3 import TD3
from stable_baselines3.common.logger import Logger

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


def test_on_the_command_the_temporal_term_is_the_change_of_pd_plus_the_correction():
    """caps_on command: the observation's last two entries are PD's command / Max here."""
    model = CapsTD3("MlpPolicy", StateEnv(), caps_temporal=1.0, caps_on_command=((2, 3), 0.5),
                    device="cpu", seed=0)
    # PD's 0.8 plus half of a full correction flies Max; -0.2 plus half of 0.5 flies 0.05.
    flown = model.flown(torch.tensor([[0.0, 0.0, 0.8, -0.2]]), torch.tensor([[1.0, 0.5]]))
    np.testing.assert_allclose(flown.numpy(), [[1.0, 0.05]], atol=1e-7)
    rng = np.random.default_rng(1)
    obs = torch.as_tensor(rng.uniform(-1, 1, (6, 4)), dtype=torch.float32)
    nxt = torch.as_tensor(rng.uniform(-1, 1, (6, 4)), dtype=torch.float32)
    dones = torch.tensor([[0.0], [1.0], [0.0], [0.0], [0.0], [0.0]])
    temporal, _ = model.smoothness(obs, nxt, dones)
    with torch.no_grad():
        def command(x):
            return (x[:, 2:] + 0.5 * model.actor(x)).clamp(-1, 1)
        step = torch.linalg.vector_norm(command(obs) - command(nxt), dim=1)
    np.testing.assert_allclose(float(temporal.detach()), float(step[[0, 2, 3, 4, 5]].mean()),
                               rtol=1e-6)


def kicks(model: TD3, n: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """A fixed batch in which PD's command (the last two entries, / Max) kicks by a std of 0.2
    between successive states while the state moves by 0.05."""
    rng = np.random.default_rng(0)
    obs = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
    obs[:, 2:] *= 0.4
    nxt = np.concatenate([np.clip(obs[:, :2] + rng.normal(0, 0.05, (n, 2)), -1, 1),
                          np.clip(obs[:, 2:] + rng.normal(0, 0.2, (n, 2)), -0.4, 0.4)],
                         axis=1).astype(np.float32)
    actions = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
    rewards = (np.sin(8 * obs[:, 0]) * actions[:, 0] + rng.normal(0, 0.1, n)).astype(np.float32)
    for i in range(n):
        model.replay_buffer.add(obs[i:i + 1], nxt[i:i + 1], actions[i:i + 1], rewards[i:i + 1],
                                np.zeros(1, np.float32), [{}])
    return obs, nxt


def test_caps_on_the_command_cancels_pds_kicks():
    """The same weight on the correction leaves PD's kicks in the command; on the command the
    actor learns to answer them, so the command that flies changes far less."""
    torch.set_num_threads(1)
    changes = {}
    for on_command in (None, ((2, 3), 0.5)):
        torch.manual_seed(0)
        model = CapsTD3("MlpPolicy", StateEnv(), caps_temporal=1.0, caps_on_command=on_command,
                        learning_rate=1e-3, batch_size=64, seed=3, device="cpu",
                        policy_kwargs={"net_arch": [64, 64]})
        model.set_logger(Logger(folder=None, output_formats=[]))
        obs, nxt = kicks(model)
        model.train(gradient_steps=400, batch_size=64)
        with torch.no_grad():
            flown = [(torch.from_numpy(x[:, 2:]) + 0.5 * model.actor(torch.from_numpy(x)))
                     .clamp(-1, 1) for x in (obs, nxt)]
        changes[on_command is not None] = float(
            torch.linalg.vector_norm(flown[0] - flown[1], dim=1).mean())
    assert changes[True] < changes[False] / 3, changes


# The stable-baselines3 whose TD3.train CapsTD3.train mirrors, and the SHA-256 of that train()'s
# normalised source (`normalised` below).
SB3_MIRRORED = ("2.9.2", "48383b6660ec86a68e3f4f93df8268386b47f597e80c5f43991d168dd4398829")


def normalised(function, drop_caps: bool = False) -> str:
    """The function's source with comments and layout dropped (parsed, then unparsed); with
    `drop_caps`, without its docstring and the `if` that adds the CAPS terms."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(function)))
    if drop_caps:
        body = tree.body[0].body
        if isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
            body.pop(0)
        tree = CapsIfDropped().visit(tree)
    return ast.unparse(tree)


class CapsIfDropped(ast.NodeTransformer):
    def visit_If(self, node: ast.If):
        names = {n.attr for n in ast.walk(node.test) if isinstance(n, ast.Attribute)}
        return None if names & {"caps_temporal", "caps_spatial"} else self.generic_visit(node)


def test_sb3_train_is_the_one_caps_td3_mirrors():
    """CapsTD3.train is a copy of SB3's TD3.train: a new SB3 must be read before it is used."""
    version, digest = SB3_MIRRORED
    source = normalised(TD3.train)
    assert hashlib.sha256(source.encode()).hexdigest() == digest, (
        f"stable-baselines3 {stable_baselines3.__version__}'s TD3.train is not the one "
        f"CapsTD3.train mirrors ({version}): carry its changes into CapsTD3.train "
        "(src/vtd3/control/caps.py), then put this version and the new hash in SB3_MIRRORED")


def test_caps_td3_train_is_sb3s_train_but_for_the_caps_terms():
    ours, sb3 = normalised(CapsTD3.train, drop_caps=True), normalised(TD3.train)
    diff = "\n".join(difflib.unified_diff(sb3.splitlines(), ours.splitlines(), "TD3.train",
                                          "CapsTD3.train", lineterm=""))
    assert ours == sb3, f"CapsTD3.train left SB3's TD3.train outside the CAPS lines:\n{diff}"


def test_with_both_weights_zero_caps_td3_trains_as_sb3s_td3():
    """Bit for bit, at a batch small enough for torch to draw the target noise element by
    element (where a draw of another form would differ in the last bits)."""
    torch.set_num_threads(1)
    weights = []
    for cls in (TD3, CapsTD3):
        torch.manual_seed(0)
        model = cls("MlpPolicy", StateEnv(), learning_rate=1e-3, batch_size=4, seed=3,
                    device="cpu", policy_kwargs={"net_arch": [16, 16]})
        model.set_logger(Logger(folder=None, output_formats=[]))
        fill(model, 200)
        model.train(gradient_steps=20, batch_size=4)
        weights.append(model.policy.state_dict())
    assert weights[0].keys() == weights[1].keys()
    assert all(torch.equal(weights[0][k], weights[1][k]) for k in weights[0])
