"""The PD baseline in TD3's behaviour policy (td3.warmup: pd in stage 1, td3.pd_share after it):
what lands in the replay buffer."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import config_with

from vtd3.config import Config, ConfigError
from vtd3.control.td3 import action_for_command, command_from_action
from vtd3.loop.evaluation import make_training_perception
from vtd3.rl.pd_guided import PDGuidedTD3
from vtd3.rl.training import StagedGaussianNoise, train_td3


def fast_cfg(**td3) -> Config:
    """The fast path with exact boxes, the paper's state and action, no CAPS: 200 PD steps,
    then 20."""
    return config_with(
        env={"box": "projected", "box_noise": "none", "relocate_steps": 40},
        td3={"random_steps": 200, "noise_steps": 10, "policy_steps": 10, "train_freq": 10,
             "gradient_steps": 2, "batch_size": 16, "observe_command": False,
             "frame_stack": 1, "caps_temporal": 0.0, "caps_spatial": 0.0, "warmup": "pd",
             "action": "absolute",
             **td3})


def pd_actions(cfg: Config, observations: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """The hand PD's commands / Max on buffered states, its derivative restarting per episode."""
    kp, kd, period = np.array(cfg.pd.kp), np.array(cfg.pd.kd), cfg.sim.control_period_s
    sign = np.array([1.0, -1.0])
    previous = np.where(starts[:, None], observations, np.roll(observations, 1, axis=0))
    command = sign * (kp * observations + kd * (observations - previous) / period)
    return np.clip(command, -cfg.sim.max_speed, cfg.sim.max_speed) / cfg.sim.max_speed


def buffered(cfg: Config) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every buffered state and action, and which of them start an episode."""
    training = train_td3(cfg, make_training_perception(cfg, {}, 0), seed=5, progress=False)
    guided = cfg.td3.warmup == "pd" or cfg.td3.pd_share > 0
    assert isinstance(training.model, PDGuidedTD3) == guided
    buffer, n = training.model.replay_buffer, cfg.td3.total_steps
    dones = buffer.dones[:n, 0].astype(bool)
    starts = np.concatenate([[True], dones[:-1]])
    return buffer.observations[:n, 0], buffer.actions[:n, 0], starts


def stage_one(cfg: Config) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stage 1's buffered states, actions, and which of them start an episode."""
    n = cfg.td3.random_steps
    return tuple(a[:n] for a in buffered(cfg))


def test_without_noise_stage_one_flies_the_pd_baseline():
    cfg = fast_cfg(noise_sigma=0.0)
    observations, actions, starts = stage_one(cfg)
    assert starts.sum() >= 5  # several placements, so the derivative restarts are exercised
    np.testing.assert_allclose(actions, pd_actions(cfg, observations, starts), atol=1e-5)


def test_stage_one_noise_is_the_stage_two_start_around_pd():
    cfg = fast_cfg(noise_sigma=0.15)
    observations, actions, starts = stage_one(cfg)
    noise = actions - pd_actions(cfg, observations, starts)
    free = np.abs(actions) < 1.0  # clipping at +-1 cuts the noise off
    assert free.mean() > 0.8
    assert noise[free].std() == pytest.approx(0.15, rel=0.15)
    assert abs(noise[free].mean()) < 0.03
    # The paper's warmup (random actions) draws no noise in stage 1; PD's draws the start's.
    schedule = StagedGaussianNoise(cfg.td3, 2, np.random.default_rng(0))
    assert schedule.std(0) == 0.15 and schedule.std(200) == 0.15
    paper = StagedGaussianNoise(fast_cfg(warmup="random").td3, 2, np.random.default_rng(0))
    assert paper.std(0) == 0.0 and paper.std(200) == 0.15


@pytest.mark.parametrize("mode", ["absolute", "increment", "residual"])
def test_action_for_command_inverts_command_from_action(mode):
    params = fast_cfg(action=mode, max_increment=0.25, max_residual=0.5,
                      observe_command=True).td3
    previous, base, max_speed = np.array([1.0, -2.0]), np.array([-1.0, 4.0]), 6.0
    for command in ([0.5, -1.5], [2.0, -0.5], [-6.0, 6.0]):
        action = action_for_command(np.array(command), previous, max_speed, params, base)
        assert np.all(np.abs(action) <= 1.0)
        flown = command_from_action(action, previous, max_speed, params, base)
        # Reachable commands are flown exactly; farther ones as far as one increment, or one
        # correction of PD's command, goes.
        expected = np.array(command)
        if mode == "increment":
            expected = np.clip(expected, previous - 0.25 * max_speed, previous + 0.25 * max_speed)
        if mode == "residual":
            expected = np.clip(expected, base - 0.5 * max_speed, base + 0.5 * max_speed)
        np.testing.assert_allclose(flown, expected, atol=1e-9)
    # PD's own command is the residual's zero; without PD's command there is nothing to correct.
    if mode == "residual":
        np.testing.assert_array_equal(action_for_command(base, previous, max_speed, params, base),
                                      [0.0, 0.0])
        with pytest.raises(ValueError, match="residual"):
            command_from_action(np.zeros(2), previous, max_speed, params)


def pd_flown(cfg: Config) -> np.ndarray:
    """Which steps after stage 1 flew PD's command."""
    observations, actions, starts = buffered(cfg)
    pd = pd_actions(cfg, observations, starts)
    return np.all(np.abs(actions - pd) < 1e-5, axis=1)[cfg.td3.random_steps:]


def test_pd_share_flies_pd_on_that_share_of_the_later_steps():
    cfg = fast_cfg(warmup="random", pd_share=0.5, random_steps=50, noise_steps=0,
                   policy_steps=200, noise_sigma=0.0)
    flown = pd_flown(cfg)
    assert flown.mean() == pytest.approx(0.5, abs=0.1)  # 200 draws: +-0.035 is one std
    # Runs of PD steps are as long as coin flips make them: the share is drawn per step.
    switches = np.count_nonzero(np.diff(flown.astype(int)))
    assert switches > 60
    assert not pd_flown(fast_cfg(warmup="random", pd_share=0.0, random_steps=50,
                                 noise_steps=0, policy_steps=200, noise_sigma=0.0)).any()


def test_pd_share_must_be_below_one():
    with pytest.raises(ConfigError, match="td3/pd_share"):
        fast_cfg(pd_share=1.0)


def test_warmup_must_be_random_or_pd():
    with pytest.raises(ConfigError, match="td3/warmup"):
        fast_cfg(warmup="expert")
