"""Critics that see the privileged state (td3.privileged_critic; asymmetric actor-critic).

On, the critics' input grows by the four privileged numbers, which are the true offsets and
relative velocity of a car placed by hand, the actor's output does not move when they do, and a
policy trained so flies rollouts, which know no truth, from the box-only observation. Off,
training is bit for bit what it was: a short training's weights hash to the digests pinned
here, on the study's recipe and on one with every observation option, stacking and the PD in
the behaviour policy."""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest
import stable_baselines3
import torch
from conftest import config_with
from test_privileged import TINY

from vtd3.analysis.figures.policy_map import S1, S2, policy_map
from vtd3.config import Config
from vtd3.control.asymmetric import PRIVILEGED_SIZE, privileged_state
from vtd3.control.observation import base_command_dims, observation_size, observed_state_dims
from vtd3.control.td3 import (
    ModelFileError,
    TD3Controller,
    command_from_action,
    residual_base,
)
from vtd3.loop.evaluation import make_controller, make_training_perception
from vtd3.loop.rollout import run_rollout
from vtd3.rl.training import build_model, make_training_env, train_td3
from vtd3.sim.trajectories import CarPose

EVERY_OPTION = {"observe_previous_state": True, "observe_base_command": True,
                "observe_integral": 0.5, "frame_stack": 2, "caps_on": "command",
                "warmup": "pd", "pd_share": 0.3}
# Weights after training with the key off (seed 2), hashed by `weights_digest`; bit-exact
# floats, so pinned to the torch and stable-baselines3 that computed them (on an x86-64 CPU).
WEIGHTS = {
    "study": "4262293835eb4f8894694079f1da938b48da535d18503b1af70b032f7b8b718e",
    "every_option": "7a2503d6c4e9f34f1b2d16c424eb2ae04125ab5af9b1776afcf359c413f0d880",
}
PINNED_ON = ("2.14.1+cu130", "2.9.2")


PRIVILEGED = {**EVERY_OPTION, "privileged_critic": True}
MAX, D = 6.0, 40.0  # the study's max speed and following distance


def tiny_cfg(**td3: object) -> Config:
    """The study's recipe on exact projected boxes, trained for TINY's 40 steps, with an exact
    start and a short trajectory to fly."""
    return config_with(env={"box": "projected", "box_noise": "none", "relocate_steps": 15},
                       drone={"start_jitter": 0.0}, td3={**TINY, **td3},
                       trajectories={"short": {"waypoints": [[30, 100], [45, 110]]}},
                       evaluate=["short"])


def first_layer(network: torch.nn.Module) -> torch.nn.Linear:
    return next(m for m in network.modules() if isinstance(m, torch.nn.Linear))


def test_the_critics_input_grows_by_the_privileged_block_and_the_actors_does_not():
    models = {}
    for on in (False, True):
        cfg = tiny_cfg(**{**EVERY_OPTION, "privileged_critic": on})
        vec = make_training_env(cfg, make_training_perception(cfg, {}, seed=0))
        models[on] = build_model(cfg, vec, seed=0, caps_sigma=cfg.td3.caps_sigma)
        vec.close()
    actor = observation_size(cfg.td3)
    assert actor == 20  # two frames of five pairs
    assert models[False].observation_space.shape == (actor,)
    assert models[True].observation_space.shape == (actor + PRIVILEGED_SIZE,)
    np.testing.assert_array_equal(models[True].observation_space.low[actor:], [-1, -1, -2, -2])
    np.testing.assert_array_equal(models[True].observation_space.high[actor:], [1, 1, 2, 2])
    for on, model in models.items():
        extra = PRIVILEGED_SIZE if on else 0
        for critic in (*model.critic.q_networks, *model.critic_target.q_networks):
            assert first_layer(critic).in_features == actor + extra + 2  # the action too
        for network in (model.actor, model.actor_target):
            assert first_layer(network).in_features == actor
    # CAPS' noise and PD's command sit where they did; the block takes no spatial noise.
    assert observed_state_dims(cfg.td3) == [0, 1, 4, 5, 10, 11, 14, 15]
    assert models[True].caps_on_command == (base_command_dims(cfg.td3), 0.5)
    assert not models[True].caps_noise_std[actor:].any()
    assert models[True].caps_noise_std[observed_state_dims(cfg.td3)].all()


def test_the_privileged_block_is_the_truth_for_a_placed_car():
    """A car 3 m right of the drone's start and 50 m ahead, driving away at 4 m/s: at the reset
    the block is (3 / D, (50 - D) / D, 0, 4 / Max) to float32; after each step it is the truth
    the flight's sample gives, and an episode's end keeps the terminal step's truth with its
    terminal observation, the next reset's with the next observation."""
    cfg = tiny_cfg(privileged_critic=True)
    vec = make_training_env(cfg, make_training_perception(cfg, {}, seed=0))
    env = vec.unwrapped.envs[0].unwrapped
    x0, y0, _ = cfg.drone.start
    env._motion = lambda car, rng: lambda t: CarPose(x0 + 3.0, y0 + 50.0 + 4.0 * t,
                                                     math.pi / 2, 4.0)
    observation = vec.reset()[0]
    np.testing.assert_allclose(observation[-4:], [3 / D, 10 / D, 0.0, 4 / MAX], atol=1e-6)
    actor = observation_size(cfg.td3)
    assert observation.shape == (actor + PRIVILEGED_SIZE,)
    ends = 0
    for action in np.random.default_rng(0).uniform(-1, 1, (20, 2)).astype(np.float32):
        observation, _, dones, infos = vec.step(action[None])
        sample = env.flight.sample()
        drone = sample.drone
        truth = [(x0 + 3.0 - drone.position[0]) / D,
                 (sample.car.y - drone.position[1] - D) / D,
                 -drone.velocity[0] / MAX, (4.0 - drone.velocity[1]) / MAX]
        if dones[0]:  # the env has reset: the terminal observation holds the step's truth
            ends += 1
            np.testing.assert_array_equal(infos[0]["terminal_observation"][-4:],
                                          infos[0]["privileged"])
            np.testing.assert_allclose(observation[0][-4:], [3 / D, 10 / D, 0.0, 4 / MAX],
                                       atol=1e-6)
        else:
            np.testing.assert_allclose(observation[0][-4:], np.clip(truth, -2, 2), atol=1e-6)
    vec.close()
    assert ends >= 1
    # Each number clipped to its bounds.
    np.testing.assert_array_equal(privileged_state((50.0, 100.0), (15.0, -20.0), D, MAX),
                                  [1, 1, 2, -2])


def test_the_actor_ignores_the_privileged_entries_and_the_critics_read_them():
    cfg = tiny_cfg(**PRIVILEGED)
    vec = make_training_env(cfg, make_training_perception(cfg, {}, seed=0))
    model = build_model(cfg, vec, seed=0)
    vec.close()
    rng = np.random.default_rng(4)
    observations = rng.uniform(-1, 1, (64, model.observation_space.shape[0])).astype(np.float32)
    other = observations.copy()
    other[:, -PRIVILEGED_SIZE:] = rng.uniform(-2, 2, (64, PRIVILEGED_SIZE))
    with torch.no_grad():
        first, second = (torch.as_tensor(o) for o in (observations, other))
        np.testing.assert_array_equal(model.actor(first).numpy(), model.actor(second).numpy())
        np.testing.assert_array_equal(model.actor_target(first).numpy(),
                                      model.actor_target(second).numpy())
        actions = model.actor(first)
        assert not torch.allclose(model.critic.q1_forward(first, actions),
                                  model.critic.q1_forward(second, actions))


def test_a_policy_trained_with_privileged_critics_flies_from_the_box(tmp_path):
    """Trained with the block, every option on and PD in the behaviour policy; the saved policy
    flies the rollout's box-only observation through `TD3Controller`, commands as the actor
    gives them whatever the block holds, and refuses a config that does not match it."""
    cfg = tiny_cfg(**PRIVILEGED)
    training = train_td3(cfg, make_training_perception(cfg, {}, seed=0), seed=2, progress=False)
    assert np.isfinite(training.log["reward"]).all()
    path = tmp_path / "model.zip"
    training.save(path, tmp_path / "training.csv")
    period = cfg.sim.control_period_s
    controller = TD3Controller(path, MAX, cfg.td3, residual_base(cfg), period_s=period)
    truths = np.random.default_rng(1).uniform(-2, 2, (3, PRIVILEGED_SIZE)).astype(np.float32)
    for state in [(0.1, -0.2), (0.3, 0.05), (-0.2, 0.4)]:
        command = controller.act(state)
        seen = controller.observation
        assert seen.shape == (observation_size(cfg.td3),)  # no privileged part
        base = seen[base_command_dims(cfg.td3)] * MAX  # PD's command, as the actor saw it
        for truth in truths:
            action, _ = controller.model.predict(np.concatenate([seen, truth]),
                                                 deterministic=True)
            flown = command_from_action(action, np.zeros(2), MAX, cfg.td3, base)
            np.testing.assert_allclose(flown, command, atol=1e-5)
    log = run_rollout(cfg, "short", make_controller(cfg, "td3", {"model": str(path)}),
                      make_training_perception(cfg, {}, seed=0), 4, progress=False)
    assert log["cmd_vx"].abs().max() > 0 and log["detected"].all()
    grid = policy_map(path, cfg.td3, MAX, residual_base(cfg), period)
    assert grid.shape == (2, len(S2), len(S1)) and np.isfinite(grid).all()
    with pytest.raises(ModelFileError, match="privileged_critic=False adds 0"):
        TD3Controller(path, MAX, tiny_cfg(**EVERY_OPTION).td3, residual_base(cfg),
                      period_s=period)


def weights_digest(model) -> str:
    """SHA-256 over the policy's tensors (actor, critics and their targets), by name."""
    digest = hashlib.sha256()
    for name, tensor in sorted(model.policy.state_dict().items()):
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().numpy().tobytes())
    return digest.hexdigest()


@pytest.mark.parametrize("recipe, td3", [("study", {}), ("every_option", EVERY_OPTION)])
def test_off_trains_the_same_weights_as_before(recipe, td3):
    if (torch.__version__, stable_baselines3.__version__) != PINNED_ON:
        pytest.skip(f"weights pinned on torch and stable-baselines3 {PINNED_ON}")
    cfg = config_with(env={"box": "projected", "box_noise": "none", "relocate_steps": 15},
                      td3={**TINY, **td3})
    training = train_td3(cfg, make_training_perception(cfg, {}, seed=0), seed=2, progress=False)
    assert weights_digest(training.model) == WEIGHTS[recipe]
