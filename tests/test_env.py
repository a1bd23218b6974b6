"""The training environment of Section 4.2.1 with the oracle perception and a small camera."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from conftest import config_with
from stable_baselines3.common.env_checker import check_env

from vtd3.control.pd import PDController
from vtd3.env import ENV_ID, GROUND_MARGIN, VisualTrackingEnv
from vtd3.perception.oracle import OraclePerception


def oracle(flight):
    return OraclePerception(flight.uid)


def make(**overlay) -> VisualTrackingEnv:
    cfg = config_with(camera={"width": 320, "height": 180}, **overlay)
    return gym.make(ENV_ID, cfg=cfg, perception=oracle).unwrapped


@pytest.fixture()
def env():
    e = make()
    yield e
    e.close()


def test_sb3_check_env_passes(env):
    with np.errstate(all="raise"):
        check_env(env, warn=True)


def test_reset_places_the_car_in_view_where_the_state_says(env):
    start = np.array(env.cfg.drone.start)
    half_fov = math.tan(math.radians(env.cfg.camera.hfov_deg) / 2)
    for seed in range(6):
        obs, info = env.reset(seed=seed)
        car, drone = info["car"], env.flight.state().position
        distance = car.y - drone[1]
        assert env.cfg.env.distance_range[0] * 0.97 < distance < env.cfg.env.distance_range[1]
        # s2 = S/S_des - 1 with S_des measured 40 m behind the same car: about (40/d)^2 - 1,
        # up to ~25 % off when the car is seen obliquely or from close (its roof shows).
        assert obs[1] + 1 == pytest.approx((40 / distance) ** 2, rel=0.3)
        assert (obs[1] > 0) == (distance < 40)
        # s1: the lateral offset over the half width of the view at that distance.
        assert obs[0] == pytest.approx((car.x - drone[0]) / (distance * half_fov), abs=0.05)
        assert abs(car.x - start[0]) <= env.cfg.env.lateral_fraction * distance * half_fov


def test_same_seed_same_episode_and_another_seed_another(env):
    def episode(seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(5):
            out.append(env.step(np.array([0.5, -0.3], np.float32))[0])
        return np.array(out)

    a, b, c = episode(3), episode(3), episode(4)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_action_is_scaled_to_the_max_speed(env):
    env.reset(seed=0)
    for _ in range(12):
        _, _, terminated, _, info = env.step(np.array([1.0, -0.5], np.float32))
        assert not terminated
    np.testing.assert_allclose(info["command"], [6.0, -3.0])
    velocity = env.flight.state().velocity
    assert velocity[0] == pytest.approx(6.0, abs=0.5)
    assert velocity[1] == pytest.approx(-3.0, abs=0.5)


def test_episode_is_truncated_after_relocate_steps():
    env = make(env={"relocate_steps": 4})
    try:
        env.reset(seed=1)
        flags = [env.step(np.zeros(2, np.float32))[2:4] for _ in range(4)]
    finally:
        env.close()
    assert flags == [(False, False)] * 3 + [(False, True)]


def test_the_paper_car_is_parked_and_a_driving_car_drives_ahead_then_stops():
    parked = make()
    driving = make(env={"drive_range": [40.0, 40.0]})
    try:
        for seed in range(4):
            _, info = parked.reset(seed=seed)
            car, motion = info["car"], parked.flight.car_motion
            assert motion(0.0) == motion(20.0) == car

            _, info = driving.reset(seed=seed)
            car, motion = info["car"], driving.flight.car_motion
            segment = driving.cfg.vehicle.segment_s
            end = motion(segment)
            length = math.dist((car.x, car.y), (end.x, end.y))
            # 40 m along its heading, or less where the ground's edge is nearer.
            assert 0.0 < length <= 40.0 + 1e-9
            assert math.atan2(end.y - car.y, end.x - car.x) == pytest.approx(car.yaw)
            assert 0.5 < max(motion(t).speed for t in np.linspace(0, segment, 34)) < 40 / 10
            assert motion(segment + 5.0) == end  # then parked
            # Shortened drives end at the margin of the 200 m x 200 m ground.
            inside = np.array([end.x, end.y, 200 - end.x, 200 - end.y]) - GROUND_MARGIN
            assert inside.min() >= -1e-6
            assert length == pytest.approx(40.0) or inside.min() == pytest.approx(0.0, abs=1e-6)
    finally:
        parked.close()
        driving.close()


def test_lost_target_terminates_with_the_penalty_and_the_last_state(env):
    obs, _ = env.reset(seed=2)
    # Full speed sideways, away from the car, until it leaves the field of view.
    away = np.array([-np.sign(obs[0]) or 1.0, 0.0], np.float32)
    for _ in range(60):
        new_obs, reward, terminated, truncated, info = env.step(away)
        if terminated:
            break
        obs = new_obs
    assert terminated and not truncated
    assert reward == env.cfg.reward.lost_target
    assert not info["detected"] and math.isnan(info["s1"]) and math.isnan(info["Rs"])
    np.testing.assert_array_equal(new_obs, obs)  # the last state that was seen


def test_pd_baseline_reaches_the_desired_state(env):
    """The task is solvable in this env: the paper's PD baseline drives (s1, s2) to zero."""
    pd = PDController(env.cfg.pd, env.cfg.sim.control_period_s, env.cfg.sim.max_speed)
    obs, _ = env.reset(seed=5)
    assert np.abs(obs).max() > 0.1
    states, rewards = [], []
    for _ in range(50):
        obs, reward, terminated, _, _ = env.step(pd.act(tuple(obs)) / env.max_speed)
        assert not terminated
        states.append(obs)
        rewards.append(reward)
    settled = np.abs(np.array(states[-20:]))
    assert settled[:, 0].mean() < 0.03
    assert settled[:, 1].mean() < 0.1
    assert sum(rewards[:10]) > 0  # progress toward the target is paid
