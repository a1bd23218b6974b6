"""The privileged reward stays in training: the actor sees the box alone whatever the env pays,
and a policy flies a rollout the same whichever reward its config names (rollouts compute no
reward, so the car's true position, which only training's simulator knows, cannot reach them)."""

from __future__ import annotations

import numpy as np
from conftest import EXACT_BOXES_CAPS_SIGMA, config_with

from vtd3.config import Config
from vtd3.loop.evaluation import make_controller, make_training_perception
from vtd3.loop.rollout import run_rollout
from vtd3.rl.env import VisualTrackingEnv
from vtd3.rl.training import make_training_env, train_td3

PRIVILEGED = {"form": "privileged", "privileged_weights": [0.05, 0.02], "change_of": "velocity",
              "change_weights": [2.0, 1.0], "lost_target": -600.0}
TINY = {"random_steps": 20, "noise_steps": 10, "policy_steps": 10, "train_freq": 10,
        "gradient_steps": 2, "batch_size": 16, "caps_sigma": EXACT_BOXES_CAPS_SIGMA}


def fast_cfg(**reward: object) -> Config:
    """The study's recipe (dense reward, residual actions, the previous command observed) on
    exact projected boxes, a short trajectory to fly, and `reward` over its reward section."""
    return config_with(env={"box": "projected", "box_noise": "none", "relocate_steps": 15},
                       td3=TINY, reward=reward,
                       trajectories={"short": {"waypoints": [[30, 100], [45, 110]]}},
                       evaluate=["short"])


def test_the_actor_sees_the_same_observations_whichever_reward_pays():
    dense, privileged = fast_cfg(), fast_cfg(**PRIVILEGED)
    spaces = [make_training_env(cfg, make_training_perception(cfg, {}, seed=0))
              for cfg in (dense, privileged)]
    assert spaces[0].observation_space == spaces[1].observation_space
    for vec in spaces:
        vec.close()
    flights = {}
    actions = np.random.default_rng(3).uniform(-1, 1, (12, 2)).astype(np.float32)
    for cfg in (dense, privileged):
        env = VisualTrackingEnv(cfg, make_training_perception(cfg, {}, seed=0))
        try:
            observations, rewards = [env.reset(seed=5)[0]], []
            for action in actions:
                observation, reward, *_ = env.step(action)
                observations.append(observation)
                rewards.append(reward)
        finally:
            env.close()
        flights[cfg.reward.form] = np.array(observations), np.array(rewards)
    np.testing.assert_array_equal(flights["dense"][0], flights["privileged"][0])
    assert not np.allclose(flights["dense"][1], flights["privileged"][1])


def test_a_policy_trained_on_the_privileged_reward_flies_without_it(tmp_path):
    """Trained on the privileged reward, the policy observes what a dense-trained one does, and
    its rollout is the same to the bit under either config."""
    privileged, dense = fast_cfg(**PRIVILEGED), fast_cfg()
    training = train_td3(privileged, make_training_perception(privileged, {}, seed=0), seed=2,
                         progress=False)
    assert np.isfinite(training.log["reward"]).all()
    model = tmp_path / "model.zip"
    training.save(model, tmp_path / "training.csv")
    env = make_training_env(dense, make_training_perception(dense, {}, seed=0))
    assert training.model.observation_space == env.observation_space
    env.close()
    logs = [run_rollout(cfg, "short", make_controller(cfg, "td3", {"model": str(model)}),
                        make_training_perception(cfg, {}, seed=0), 4, progress=False)
            for cfg in (privileged, dense)]
    assert logs[0].to_csv(index=False) == logs[1].to_csv(index=False)
    assert logs[0]["cmd_vx"].abs().max() > 0  # the policy flew
