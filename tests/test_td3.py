"""TD3 training (three stages, determinism, NaN guard) and the trained controller."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import ROOT, rendered_config_with

from vtd3.config import Config, ConfigError
from vtd3.control.pd import PDController
from vtd3.control.td3 import ModelFileError, TD3Controller
from vtd3.loop.evaluation import make_controller
from vtd3.perception.base import Detection
from vtd3.perception.oracle import OraclePerception
from vtd3.rl.training import (
    LOG_COLUMNS,
    NonFiniteTrainingError,
    StagedGaussianNoise,
    stage_of,
    train_td3,
)
from vtd3.sim.camera import Box

# A short run: 60 random steps, 40 noisy, 20 pure policy; an update of 10 gradient steps every
# 20 steps; a new car placement every 30 steps; the rendered recipe of conftest.RENDERED_TRAINING.
# The actor sees the paper's state (s1, s2) alone; the study's previous-command observation has
# its own test.
SHORT = {"random_steps": 60, "noise_steps": 40, "policy_steps": 20, "train_freq": 20,
         "gradient_steps": 10, "batch_size": 16, "observe_command": False}
GRID = np.array([[s1, s2] for s1 in (-0.5, -0.1, 0.0, 0.1, 0.5) for s2 in (-0.5, 0.0, 0.5, 2.0)],
                np.float32)


def short_cfg(**td3) -> Config:
    return rendered_config_with(camera={"width": 320, "height": 180},
                                env={"relocate_steps": 30}, td3={**SHORT, **td3})


def oracle(flight):
    return OraclePerception(flight.uid)


@pytest.fixture(scope="module")
def trained():
    cfg = short_cfg()
    return cfg, train_td3(cfg, oracle, seed=7, progress=False)


def test_stages_follow_the_config():
    p = short_cfg().td3
    assert [stage_of(k, p) for k in (0, 59, 60, 99, 100, 119)] == [1, 1, 2, 2, 3, 3]


def test_noise_is_zero_then_decaying_gaussian_then_zero():
    cfg = rendered_config_with(td3={"random_steps": 3, "noise_steps": 4000, "policy_steps": 1,
                                    "noise_sigma": 0.15, "noise_decay": 0.998})
    noise = StagedGaussianNoise(cfg.td3, 2, np.random.default_rng(0))
    assert noise.std(2) == 0.0 and noise.std(4003) == 0.0
    assert noise.std(3) == pytest.approx(0.15)
    assert noise.std(3 + 500) == pytest.approx(0.15 * 0.998**500)
    draws = np.array([noise() for _ in range(4004)])
    assert not draws[:3].any() and not draws[4003:].any()
    noise.reset()  # an episode end must not restart the per-step decay
    assert noise.calls == 4004
    # Each stage-2 draw over its own std is standard normal.
    z = draws[3:4003] / np.array([noise.std(k) for k in range(3, 4003)])[:, None]
    assert z.mean() == pytest.approx(0.0, abs=0.05)
    assert z.std() == pytest.approx(1.0, abs=0.05)


def test_training_log_has_one_row_per_step_and_the_stages(trained):
    cfg, training = trained
    log = training.log
    assert list(log.columns) == LOG_COLUMNS
    assert log["step"].tolist() == list(range(cfg.td3.total_steps))
    assert (log.groupby("stage").size() == [60, 40, 20]).all()
    # Stage 1 is uniform in [-6, 6]: mean |v| about 3 m/s on each axis.
    random_actions = log.loc[log["stage"] == 1, ["action_vx", "action_vy"]].abs()
    assert random_actions.mean().between(2.0, 4.0).all()
    assert log["episode"].max() >= 3  # relocated every 30 steps (or sooner when lost)
    seen = log[log["detected"]]
    W1, W2, W3 = cfg.reward.weights
    total = W1 * seen["Rs"] + W2 * seen["Rspeed"] + W3 * seen["Rstability"]
    np.testing.assert_allclose(seen["reward"], total, rtol=1e-5)


def test_same_seed_same_policy_other_seed_other_policy(trained):
    cfg, first = trained
    again = train_td3(cfg, oracle, seed=7, progress=False)
    other = train_td3(cfg, oracle, seed=8, progress=False)
    a = first.model.predict(GRID, deterministic=True)[0]
    np.testing.assert_allclose(again.model.predict(GRID, deterministic=True)[0], a)
    np.testing.assert_array_equal(again.log["reward"], first.log["reward"])
    assert not np.allclose(other.model.predict(GRID, deterministic=True)[0], a)


class NanAfter:
    """Perception that reports a box of NaN coordinates from its n-th frame on."""

    renders = True
    reads_segmentation = True

    def __init__(self, flight, n: int) -> None:
        self.inner, self.n, self.frames = OraclePerception(flight.uid), n, 0

    def reset(self) -> None:
        """Stateless."""

    def observe(self, frame):
        self.frames += 1
        if self.frames < self.n:
            return self.inner.observe(frame)
        return Detection(Box(math.nan, 0.0, math.nan, 10.0), 1.0, 1)


def test_nan_in_the_observation_stops_training():
    # Frame 1 is the reset's, so the 10th frame is seen on the 9th step, after 8 complete ones.
    with pytest.raises(NonFiniteTrainingError,
                       match=r"after 8 of 120 steps .*found nan in observations"):
        train_td3(short_cfg(), lambda flight: NanAfter(flight, 10), seed=0, progress=False)


def test_saved_model_drives_the_controller_deterministically(trained, tmp_path):
    cfg, training = trained
    model, csv = tmp_path / "model.zip", tmp_path / "training.csv"
    training.save(model, csv)
    assert csv.read_text().splitlines()[0] == ",".join(LOG_COLUMNS)
    controller = TD3Controller(model, cfg.sim.max_speed, cfg.td3)
    expected = training.model.predict(GRID, deterministic=True)[0] * cfg.sim.max_speed
    actions = np.array([controller.act(tuple(s)) for s in GRID])
    np.testing.assert_allclose(actions, expected, atol=1e-5)  # float32, batched or not
    assert np.abs(actions).max() <= cfg.sim.max_speed
    # Through the rollout's factory, with the model from the job's inputs.
    act = make_controller(cfg, "td3", {"model": str(model)})
    np.testing.assert_allclose(act(tuple(GRID[3])), expected[3], atol=1e-5)


def test_td3_paper_flies_as_the_papers_recipe_trained_it(trained, tmp_path, monkeypatch, cfg):
    """Beside the study's residual TD3, controller td3_paper reads the paper's recipe (absolute
    action on (s1, s2) alone), which the short run here trains."""
    _, training = trained
    training.model.save(tmp_path / "model.zip")
    monkeypatch.chdir(ROOT)  # td3_paper.recipe is relative to the workflow's directory
    assert (cfg.td3.action, cfg.td3.observe_command) == ("residual", True)
    act = make_controller(cfg, "td3_paper", {"model": str(tmp_path / "model.zip")})
    expected = training.model.predict(GRID, deterministic=True)[0] * cfg.sim.max_speed
    np.testing.assert_allclose([act(tuple(s)) for s in GRID], expected, atol=1e-5)


def test_no_target_hovers_or_holds(trained, tmp_path):
    cfg, training = trained
    training.model.save(tmp_path / "model.zip")
    hover = TD3Controller(tmp_path / "model.zip", cfg.sim.max_speed, cfg.td3)
    hold = TD3Controller(tmp_path / "model.zip", cfg.sim.max_speed,
                         short_cfg(lost_target="hold").td3)
    last = hold.act((0.5, -0.5))
    hover.act((0.5, -0.5))
    np.testing.assert_array_equal(hover.act(None), [0.0, 0.0])
    np.testing.assert_array_equal(hold.act(None), last)


def test_stacked_states_reach_the_actor_oldest_first(tmp_path):
    cfg = short_cfg(frame_stack=2)
    training = train_td3(cfg, oracle, seed=3, progress=False)
    assert training.model.observation_space.shape == (4,)
    training.model.save(tmp_path / "model.zip")
    controller = TD3Controller(tmp_path / "model.zip", cfg.sim.max_speed, cfg.td3)

    def expected(stack):
        action = training.model.predict(np.array(stack, np.float32), deterministic=True)[0]
        return action * cfg.sim.max_speed

    a, b, c = (0.3, -0.2), (0.1, 0.4), (-0.4, 0.0)
    np.testing.assert_allclose(controller.act(a), expected([0, 0, *a]), atol=1e-5)
    np.testing.assert_allclose(controller.act(b), expected([*a, *b]), atol=1e-5)
    # A loss restarts the stack, as the end of a training episode does.
    controller.act(None)
    np.testing.assert_allclose(controller.act(c), expected([0, 0, *c]), atol=1e-5)
    # The policy map's steady point: every stacked frame is the state, as after hovering there.
    controller.reset(at=b)
    np.testing.assert_allclose(controller.act(b), expected([*b, *b]), atol=1e-5)


def test_previous_command_is_observed_in_training_and_in_rollouts(tmp_path):
    cfg = short_cfg(observe_command=True)
    training = train_td3(cfg, oracle, seed=3, progress=False)
    assert training.model.observation_space.shape == (4,)
    # In training the last two numbers are the action just flown (in units of Max): the
    # replay buffer's next observation carries the action stored beside it.
    buffer = training.model.replay_buffer
    n = buffer.pos
    next_command = buffer.next_observations[:n, 0, 2:]
    np.testing.assert_allclose(next_command, np.clip(buffer.actions[:n, 0], -1, 1), atol=1e-6)
    # A reset starts from zero (the drone hovers), then the first action shows up.
    assert np.all(buffer.observations[0, 0, 2:] == 0.0)
    training.model.save(tmp_path / "model.zip")
    controller = TD3Controller(tmp_path / "model.zip", cfg.sim.max_speed, cfg.td3)

    def expected(obs):
        action = training.model.predict(np.array(obs, np.float32), deterministic=True)[0]
        return action * cfg.sim.max_speed

    a, b = (0.3, -0.2), (0.1, 0.4)
    first = controller.act(a)
    np.testing.assert_allclose(first, expected([*a, 0, 0]), atol=1e-5)
    np.testing.assert_allclose(controller.act(b), expected([*b, *first / cfg.sim.max_speed]),
                               atol=1e-5)
    # A config that expects another layout (here two stacked frames) refuses the model.
    with pytest.raises(ModelFileError, match=r"observes 4 numbers.*frame_stack=2 frames of "
                                              r"\(state, command\) make 8"):
        TD3Controller(tmp_path / "model.zip", cfg.sim.max_speed, short_cfg(frame_stack=2,
                      observe_command=True).td3)


def test_increment_action_is_integrated_in_training_and_in_rollouts(tmp_path):
    cfg = short_cfg(observe_command=True, action="increment", max_increment=0.25)
    training = train_td3(cfg, oracle, seed=3, progress=False)
    # In training the observed command is the last one plus a quarter of the clipped action,
    # kept in [-1, 1], and it restarts from zero after every episode end.
    buffer = training.model.replay_buffer
    n = buffer.pos
    previous, following = buffer.observations[:n, 0, 2:], buffer.next_observations[:n, 0, 2:]
    expected = np.clip(previous + 0.25 * np.clip(buffer.actions[:n, 0], -1, 1), -1, 1)
    np.testing.assert_allclose(following, expected, atol=1e-6)
    assert np.abs(following - previous).max() <= 0.25 + 1e-6
    training.model.save(tmp_path / "model.zip")
    controller = TD3Controller(tmp_path / "model.zip", cfg.sim.max_speed, cfg.td3)
    max_speed, last = cfg.sim.max_speed, np.zeros(2)
    for state in [(0.3, -0.2), (0.1, 0.4), (-0.2, 0.1)]:
        action = training.model.predict(np.array([*state, *last / max_speed], np.float32),
                                         deterministic=True)[0]
        last = np.clip(last + 0.25 * max_speed * np.clip(action, -1, 1), -max_speed, max_speed)
        np.testing.assert_allclose(controller.act(state), last, atol=1e-5)


def test_increment_action_needs_the_previous_command_observed():
    with pytest.raises(ConfigError, match="td3/action"):
        short_cfg(observe_command=False, action="increment")


def test_residual_action_corrects_pd_in_training_and_in_rollouts(tmp_path):
    cfg = short_cfg(action="residual", max_residual=0.5)
    training = train_td3(cfg, oracle, seed=3, progress=False)
    training.model.save(tmp_path / "model.zip")
    with pytest.raises(ValueError, match="residual"):
        TD3Controller(tmp_path / "model.zip", cfg.sim.max_speed, cfg.td3)
    controller = make_controller(cfg, "td3", {"model": str(tmp_path / "model.zip")})
    shadow = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
    max_speed = cfg.sim.max_speed
    states = [(0.3, -0.2), (0.1, 0.4), None, (-0.2, 0.1), (-0.1, 0.0)]
    for state in states:
        pd_command = shadow.act(state)  # its derivative restarts after the loss, as PD's does
        command = controller(state)
        if state is None:
            np.testing.assert_array_equal(command, [0.0, 0.0])  # hover, as PD
            continue
        action = training.model.predict(np.array(state, np.float32), deterministic=True)[0]
        expected = np.clip(pd_command + 0.5 * max_speed * action, -max_speed, max_speed)
        np.testing.assert_allclose(command, expected, atol=1e-5)


def test_missing_or_corrupt_model_file_is_named(tmp_path):
    missing = tmp_path / "seed0" / "model.zip"
    with pytest.raises(ModelFileError, match=str(missing)):
        TD3Controller(missing, 6.0, short_cfg().td3)
    corrupt = tmp_path / "model.zip"
    corrupt.write_bytes(b"not a zip archive")
    with pytest.raises(ModelFileError, match=str(corrupt)):
        TD3Controller(corrupt, 6.0, short_cfg().td3)
    with pytest.raises(ValueError, match="inputs\\['model'\\]"):
        make_controller(short_cfg(), "td3", {})


def test_config_rejects_a_lost_target_penalty_that_pays():
    # -(W2 + W3) v / (1 - gamma) = -(0.1 + 0.2) / 0.01 = -30 with the schema's W3 = 0.2.
    paper_weights = {"weights": [100.0, 0.1, 0.2]}
    with pytest.raises(ConfigError, match=r"reward/lost_target.*-30"):
        rendered_config_with(reward={**paper_weights, "lost_target": -20.0})
    cfg = rendered_config_with(reward={**paper_weights, "lost_target": -31.0})
    assert cfg.reward.lost_target == -31.0
    # The study's W3 = 1 moves the bound to -110.
    with pytest.raises(ConfigError, match=r"reward/lost_target.*-110"):
        rendered_config_with(reward={"lost_target": -100.0})


def test_policy_map_is_the_controller_over_the_state_grid(trained, tmp_path):
    from vtd3.analysis.figures.policy_map import S1, S2, fig17_policy_map, policy_map

    cfg, training = trained
    training.model.save(tmp_path / "model.zip")
    grid = policy_map(tmp_path / "model.zip", cfg.td3, cfg.sim.max_speed)
    assert grid.shape == (2, len(S2), len(S1))
    i, j = 10, 50
    controller = TD3Controller(tmp_path / "model.zip", cfg.sim.max_speed, cfg.td3)
    np.testing.assert_allclose(grid[:, i, j] * cfg.sim.max_speed,
                               controller.act((float(S1[j]), float(S2[i]))), atol=1e-6)
    assert np.abs(grid).max() <= 1.0
    fig17_policy_map({7: tmp_path / "model.zip"}, cfg.td3, cfg.sim.max_speed,
                     tmp_path / "fig17.png", tmp_path / "fig17.pdf")
    assert (tmp_path / "fig17.png").stat().st_size > 10_000
