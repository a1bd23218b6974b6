"""What the TD3 actor sees (control/observation.py): each part of a frame by hand over a few
steps, the bounds of each part, the defaults' frames as they were, and the training env and the
rollout controller building the same vectors from the same history, stacked, through resets
and a lost car."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EXACT_BOXES_CAPS_SIGMA, config_with

from vtd3.config import TD3Params
from vtd3.control.observation import (
    Observer,
    base_command_dims,
    frame_parts,
    observed_state_dims,
)
from vtd3.control.pd import PDController
from vtd3.control.td3 import TD3Controller, residual_base
from vtd3.loop.evaluation import make_training_perception
from vtd3.rl.training import build_model, make_training_env

MAX, T = 6.0, 0.3  # the study's max speed and control period
ZERO = np.zeros(2)


def params(**td3: object) -> TD3Params:
    """The study's td3 section (residual action, previous command observed) with `td3` over it."""
    return config_with(td3=td3).td3


def f32(*values: float) -> np.ndarray:
    return np.array(values, np.float32)


def test_the_default_frames_are_todays():
    # The paper's state alone: the float32 state, whatever flew.
    paper = Observer(params(observe_command=False), MAX)
    assert paper.parts == ("state",)
    np.testing.assert_array_equal(paper.see((0.3, -0.2), [1.2, -3.0]), f32(0.3, -0.2))
    np.testing.assert_array_equal(paper.unseen([6.0, 6.0]), f32(0.3, -0.2))
    np.testing.assert_array_equal(paper.bounds[0], f32(-1, -1))
    np.testing.assert_array_equal(paper.bounds[1], f32(1, np.inf))
    # The study's: the state and the command flown before it, over Max; after a loss the last
    # state with the command just flown.
    study = Observer(params(), MAX)
    assert study.parts == ("state", "command")
    np.testing.assert_array_equal(study.see((0.1, 0.25), [1.5, -3.0]), f32(0.1, 0.25, 0.25, -0.5))
    np.testing.assert_array_equal(study.unseen([3.0, 0.6]), f32(0.1, 0.25, 0.5, 0.1))
    np.testing.assert_array_equal(study.bounds[0], f32(-1, -1, -1, -1))
    np.testing.assert_array_equal(study.bounds[1], f32(1, np.inf, 1, 1))
    assert observed_state_dims(params(frame_stack=2)) == [0, 1, 4, 5]


def test_the_previous_state_is_the_last_one_seen_and_the_state_after_a_restart():
    observer = Observer(params(observe_command=False, observe_previous_state=True), MAX)
    frames = [observer.see(s, ZERO) for s in [(0.3, -0.2), (0.1, 0.4), (-0.2, 0.1)]]
    np.testing.assert_array_equal(frames, [f32(0.3, -0.2, 0.3, -0.2), f32(0.1, 0.4, 0.3, -0.2),
                                           f32(-0.2, 0.1, 0.1, 0.4)])
    observer.unseen(ZERO)  # a step without a state leaves the history as it was
    np.testing.assert_array_equal(observer.see((0.0, 0.5), ZERO), f32(0.0, 0.5, -0.2, 0.1))
    observer.restart()  # at rest, as PD's derivative restarts
    np.testing.assert_array_equal(observer.see((0.5, 0.0), ZERO), f32(0.5, 0.0, 0.5, 0.0))
    np.testing.assert_array_equal(observer.bounds[1], f32(1, np.inf, 1, np.inf))
    np.testing.assert_array_equal(observer.bounds[0], f32(-1, -1, -1, -1))


def test_the_base_command_is_pds_over_max():
    observer = Observer(params(observe_command=False, observe_base_command=True), MAX)
    np.testing.assert_array_equal(observer.see((0.3, -0.2), ZERO, base=[6.0, -1.5]),
                                  f32(0.3, -0.2, 1.0, -0.25))
    np.testing.assert_array_equal(observer.bounds[0], f32(-1, -1, -1, -1))
    np.testing.assert_array_equal(observer.bounds[1], f32(1, np.inf, 1, 1))
    with pytest.raises(ValueError, match="base"):
        observer.see((0.3, -0.2), ZERO)


def test_the_integral_leaks_and_restarts():
    observer = Observer(params(observe_command=False, observe_integral=0.5), MAX, period_s=T)
    frames = [observer.see(s, ZERO) for s in [(0.2, -0.4), (0.1, 0.2), (-0.3, 0.5)]]
    # I0 = s0 T; I1 = I0 / 2 + s1 T; I2 = I1 / 2 + s2 T.
    np.testing.assert_allclose(np.array(frames)[:, 2:], [[0.06, -0.12], [0.06, 0.0],
                                                         [-0.06, 0.15]], atol=1e-7)
    np.testing.assert_allclose(observer.unseen(ZERO)[2:], [-0.06, 0.15], atol=1e-7)
    observer.restart()
    np.testing.assert_allclose(observer.see((0.1, 0.1), ZERO)[2:], [0.03, 0.03], atol=1e-7)
    # |I1| <= T / (1 - leak) = 0.6, as I2 >= -0.6.
    np.testing.assert_allclose(observer.bounds[0], [-1, -1, -0.6, -0.6], rtol=1e-7)
    np.testing.assert_allclose(observer.bounds[1], [1, np.inf, 0.6, np.inf], rtol=1e-7)
    with pytest.raises(ValueError, match="period_s"):
        Observer(params(observe_integral=0.5), MAX)


def test_every_part_in_its_order_and_a_drone_settled_at_a_state():
    p = params(observe_previous_state=True, observe_base_command=True, observe_integral=0.5,
               frame_stack=2)
    assert frame_parts(p) == ("state", "command", "previous_state", "base_command", "integral")
    observer = Observer(p, MAX, period_s=T)
    assert observer.size == 10
    frame = observer.see((0.2, -0.4), [3.0, 1.5], base=[1.2, -0.6])
    np.testing.assert_allclose(frame, [0.2, -0.4, 0.5, 0.25, 0.2, -0.4, 0.2, -0.1, 0.06, -0.12],
                               atol=1e-7)
    # Hovered at the state: no command, no motion, the integral at s T / (1 - leak).
    settled = observer.settle((0.2, -0.4), base=[1.2, -0.6])
    np.testing.assert_allclose(settled, [0.2, -0.4, 0, 0, 0.2, -0.4, 0.2, -0.1, 0.12, -0.24],
                               atol=1e-7)
    np.testing.assert_allclose(observer.see((0.2, -0.4), ZERO, base=[1.2, -0.6]), settled,
                               atol=1e-7)
    # The box's readings of both frames take CAPS' spatial noise; PD's command is the last
    # frame's.
    assert observed_state_dims(p) == [0, 1, 4, 5, 10, 11, 14, 15]
    assert base_command_dims(p) == [16, 17]


class Dropping:
    """The projected box, lost on every `every`-th frame (the reset's included)."""

    def __init__(self, inner, every: int) -> None:
        self.inner, self.every, self.frames = inner, every, 0
        self.renders, self.reads_segmentation = inner.renders, inner.reads_segmentation

    def reset(self) -> None:
        self.inner.reset()

    def observe(self, frame):
        self.frames += 1
        seen = self.inner.observe(frame)
        return None if self.frames % self.every == 0 else seen


def test_training_and_the_controller_see_the_same_vectors(tmp_path):
    """Every option on, two frames stacked, on the fast path: the env's stacked observation is
    the parts by hand from the states, commands and PD's commands of the flight, and the rollout
    controller fed the same states and commands builds it to the bit, through truncations
    (a fresh flight) and lost cars (an episode end in training, a restart in rollouts)."""
    cfg = config_with(env={"box": "projected", "box_noise": "none", "relocate_steps": 6},
                      td3={"observe_previous_state": True, "observe_base_command": True,
                           "observe_integral": 0.5, "frame_stack": 2, "caps_on": "command",
                           "caps_sigma": EXACT_BOXES_CAPS_SIGMA})
    projected = make_training_perception(cfg, {}, seed=0)
    vec = make_training_env(cfg, lambda flight: Dropping(projected(flight), 11))
    model = build_model(cfg, vec, seed=0)
    low, high = Observer(cfg.td3, MAX, T).bounds  # the frame's bounds, for both frames
    np.testing.assert_array_equal(model.observation_space.low, np.tile(low, 2))
    np.testing.assert_array_equal(model.observation_space.high, np.tile(high, 2))
    assert model.caps_on_command == ([16, 17], 0.5)  # PD's command in the last frame
    model.save(tmp_path / "model.zip")
    controller = TD3Controller(tmp_path / "model.zip", MAX, cfg.td3, residual_base(cfg),
                               period_s=T)
    shadow = PDController(cfg.pd, T, MAX)

    observation = vec.reset()[0]
    info = vec.unwrapped.reset_infos[0]
    previous, command, integral, older = None, ZERO, ZERO, np.zeros(10, np.float32)
    ends = {"lost": 0, "truncated": 0}
    for action in np.random.default_rng(1).uniform(-1, 1, (30, 2)).astype(np.float32):
        state = np.array([info["s1"], info["s2"]])
        seen = state.astype(np.float32).astype(float)
        integral = 0.5 * integral + seen * T
        newest = np.concatenate([seen, command / MAX, seen if previous is None else previous,
                                 shadow.act(tuple(state)) / MAX, integral])
        np.testing.assert_allclose(observation, np.concatenate([older, newest]), atol=1e-6)
        controller.act(tuple(state))
        np.testing.assert_array_equal(controller.observation, observation)
        older, previous = observation[10:], seen

        observation, _, dones, infos = vec.step(action[None])
        observation, info = observation[0], infos[0]
        command = info["command"]
        if not info["detected"]:  # the terminal frame: the last one with the command flown
            ends["lost"] += 1
            terminal = infos[0]["terminal_observation"]
            expected = older.copy()
            expected[2:4] = command / MAX
            np.testing.assert_array_equal(terminal[10:], expected)
            controller.act(None)  # hovers: no command, as after a reset
        elif dones[0]:
            ends["truncated"] += 1
            controller.reset()
        else:
            controller.flew(command)
        if dones[0]:
            info = vec.unwrapped.reset_infos[0]
            previous, command, integral, older = None, ZERO, ZERO, np.zeros(10, np.float32)
            shadow.reset()
    vec.close()
    assert ends["lost"] >= 1 and ends["truncated"] >= 1, ends
    # The policy map's steady point: both frames those of a drone hovering at the state.
    at = (0.2, -0.1)
    controller.reset(at=at)
    controller.act(at)
    hovering = [*at, 0.0, 0.0, *at, *PDController(cfg.pd, T, MAX).act(at) / MAX, 0.12, -0.06]
    np.testing.assert_allclose(controller.observation, hovering * 2, atol=1e-6)
