"""The training environment of Section 4.2.1 with the oracle perception and a small camera."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
from conftest import rendered_config_with
from stable_baselines3.common.env_checker import check_env

from vtd3.control.pd import PDController
from vtd3.perception.oracle import OraclePerception
from vtd3.rl.env import ENV_ID, GROUND_MARGIN, VisualTrackingEnv


def oracle(flight):
    return OraclePerception(flight.uid)


def make(**overlay) -> VisualTrackingEnv:
    cfg = rendered_config_with(camera={"width": 320, "height": 180}, **overlay)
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


def test_increment_action_ramps_the_command_by_at_most_max_increment():
    e = make(td3={"action": "increment", "max_increment": 0.25, "observe_command": True})
    try:
        e.reset(seed=0)
        commands = [e.step(np.array([1.0, -0.5], np.float32))[4]["command"] for _ in range(6)]
    finally:
        e.close()
    # +1.5 m/s a step on x up to Max (6 m/s), -0.75 m/s a step on y: the velocity form.
    np.testing.assert_allclose([c[0] for c in commands], [1.5, 3.0, 4.5, 6.0, 6.0, 6.0])
    np.testing.assert_allclose([c[1] for c in commands], [-0.75 * k for k in range(1, 7)])


def test_residual_action_corrects_the_pd_command_for_the_state_the_actor_saw():
    e = make(td3={"action": "residual", "max_residual": 0.5})
    shadow = PDController(e.cfg.pd, e.cfg.sim.control_period_s, e.cfg.sim.max_speed)
    try:
        # An output of zero flies PD itself, derivative included; the PD restarts at a reset.
        for seed in (0, 1):
            obs, _ = e.reset(seed=seed)
            shadow.reset()
            for _ in range(8):
                pd_command = shadow.act(tuple(map(float, obs)))
                obs, _, terminated, _, info = e.step(np.zeros(2, np.float32))
                assert not terminated
                np.testing.assert_allclose(info["command"], pd_command, atol=1e-4)
        # An output u adds u * max_residual * Max (here +-3 m/s at most), kept within +-Max.
        obs, _ = e.reset(seed=2)
        shadow.reset()
        commands, expected = [], []
        for _ in range(6):
            pd_command = shadow.act(tuple(map(float, obs)))
            obs, _, _, _, info = e.step(np.array([1.0, -0.5], np.float32))
            commands.append(info["command"])
            expected.append(np.clip(pd_command + [3.0, -1.5], -6.0, 6.0))
    finally:
        e.close()
    np.testing.assert_allclose(commands, expected, atol=1e-3)
    assert np.ptp(np.array(commands)[:, 0]) > 0.5  # PD's part moves: not a constant offset


def test_the_info_holds_the_state_and_the_residual_base_for_it():
    """At a reset and after each step: s1 and s2 in full precision (the observation is their
    float32) and PD's command for that state, which a zero output flies next."""
    e = make(td3={"action": "residual", "max_residual": 0.5})
    shadow = PDController(e.cfg.pd, e.cfg.sim.control_period_s, e.cfg.sim.max_speed)
    try:
        obs, info = e.reset(seed=3)
        for _ in range(5):
            np.testing.assert_array_equal(obs, np.float32([info["s1"], info["s2"]]))
            base = shadow.act((info["s1"], info["s2"]))
            np.testing.assert_array_equal(info["base"], base)
            obs, _, terminated, _, info = e.step(np.zeros(2, np.float32))
            assert not terminated
            np.testing.assert_array_equal(info["command"], base)
    finally:
        e.close()
    absolute = make()
    try:
        assert absolute.reset(seed=3)[1]["base"] is None
        assert absolute.step(np.zeros(2, np.float32))[4]["base"] is None
    finally:
        absolute.close()


def test_episode_is_truncated_after_relocate_steps():
    env = make(env={"relocate_steps": 4})
    try:
        env.reset(seed=1)
        flags = [env.step(np.zeros(2, np.float32))[2:4] for _ in range(4)]
    finally:
        env.close()
    assert flags == [(False, False)] * 3 + [(False, True)]


def test_the_paper_car_is_parked_and_a_moving_car_drives_a_random_path_on_the_ground():
    parked = make()
    moving = make(env={"moving_fraction": 1.0, "legs": [2, 3], "leg_length": [20.0, 60.0]})
    try:
        headings = []
        for seed in range(6):
            _, info = parked.reset(seed=seed)
            car, motion = info["car"], parked.flight.car_motion
            assert motion(0.0) == motion(20.0) == car

            _, info = moving.reset(seed=seed)
            car, motion = info["car"], moving.flight.car_motion
            poses = [motion(t) for t in np.arange(0.0, 80.0, 0.3)]
            assert poses[0] == car
            speeds = np.array([pose.speed for pose in poses])
            # The evaluation's profile: up to cruise (at most 60 m in 12.5 s), then a stop.
            assert 1.0 < speeds.max() <= 60.0 / 12.5 + 1e-9
            assert speeds.min() == 0.0
            headings.append(len({round(pose.yaw, 3) for pose in poses if pose.speed > 0.5}))
            xy = np.array([(pose.x, pose.y) for pose in poses])
            assert (np.abs(xy - 100.0) <= 100.0 - GROUND_MARGIN + 1e-6).all()
        assert max(headings) >= 2  # at least one path turns
    finally:
        parked.close()
        moving.close()


def test_moving_fraction_mixes_parked_and_moving_episodes():
    env = make(env={"moving_fraction": 0.5})
    try:
        moving = 0
        for seed in range(20):
            _, info = env.reset(seed=seed)
            moving += env.flight.car_motion(15.0) != info["car"]
    finally:
        env.close()
    assert 4 <= moving <= 16


def test_fast_path_renders_nothing_and_sees_what_the_camera_would():
    from vtd3.loop.evaluation import make_training_perception

    cfg = rendered_config_with(camera={"width": 320, "height": 180},
                               env={"box": "projected", "box_noise": "none"})
    fast = VisualTrackingEnv(cfg, make_training_perception(cfg, {}, seed=0))
    slow = VisualTrackingEnv(cfg, oracle)
    try:
        check_env(fast, warn=True)
        calls = []
        fast.flight.render = lambda: calls.append(1)  # must never be called
        obs_fast, _ = fast.reset(seed=4)
        obs_slow, _ = slow.reset(seed=4)
        for _ in range(8):
            action = np.array([0.3, -0.2], np.float32)
            obs_fast = fast.step(action)[0]
            obs_slow = slow.step(action)[0]
        assert calls == []
        # The same placement and flight: within a pixel of the mask box, so s1 within
        # 2 / x_des and s2 within a few per cent.
        assert obs_fast[0] == pytest.approx(obs_slow[0], abs=2 / 160)
        assert obs_fast[1] == pytest.approx(obs_slow[1], abs=0.06)
    finally:
        fast.close()
        slow.close()


def test_dense_reward_penalises_the_error_and_the_change_of_command():
    env = make(reward={"form": "dense", "lost_target": -250.0})
    try:
        env.reset(seed=0)
        _, r1, *_, info1 = env.step(np.array([0.5, 0.0], np.float32))
        _, r2, *_, info2 = env.step(np.array([-0.5, 0.0], np.float32))
    finally:
        env.close()
    assert r1 == pytest.approx(info1["Rerror"] + info1["Rchange"])
    assert info1["Rchange"] == pytest.approx(-(0.5**2) / 8)  # from hover (zero) to 0.5 Max
    assert info2["Rchange"] == pytest.approx(-(1.0**2) / 8)  # from +0.5 to -0.5 Max
    assert r2 == pytest.approx(info2["Rerror"] + info2["Rchange"])


def test_measured_terms_are_the_metrics_of_the_flight_they_price():
    """Over an episode, the mean of -Rjitter and -Rjerk is JvX^2 + JvY^2 and JrmsX^2 + JrmsY^2,
    and of -Rx and -Ry the Xdif and Ydif, of the drone's velocity and the car's and drone's
    positions sampled at the log rate as a rollout logs them (the jerk's series starting at
    rest before the first step, the errors' after the first command was set)."""
    from vtd3.analysis.metrics import jerk_rms, tracking_metrics, velocity_jitter
    from vtd3.loop.evaluation import make_training_perception

    cfg = rendered_config_with(camera={"width": 320, "height": 180},
                               env={"box": "projected", "box_noise": "none",
                                    "moving_fraction": 1.0})
    env = VisualTrackingEnv(cfg, make_training_perception(cfg, {}, seed=0))
    samples, fly = [], env.flight.fly

    def logged(vx, vy, on_sample):
        fly(vx, vy, lambda sample: (samples.append(sample), on_sample(sample)))

    env.flight.fly = logged
    try:
        env.reset(seed=6)
        infos = []
        for k in range(12):
            *_, terminated, truncated, info = env.step(
                np.array([0.6 * math.sin(k), 0.4 * math.cos(2 * k)], np.float32))
            assert not (terminated or truncated)
            infos.append(info)
        samples.append(env.flight.sample())
    finally:
        env.close()
    log = pd.DataFrame([(s.t, *s.drone.position, *s.drone.velocity[:2], s.car.x, s.car.y)
                        for s in samples],
                       columns=["t", "drone_x", "drone_y", "drone_z", "drone_vx", "drone_vy",
                                "vehicle_x", "vehicle_y"])
    mean = {term: -np.mean([info[term] for info in infos]) for term in ("Rjitter", "Rjerk",
                                                                        "Rx", "Ry")}
    dt = cfg.sim.log_period_s
    jitter = sum(velocity_jitter(log[f"drone_v{axis}"].to_numpy()) ** 2 for axis in "xy")
    at_rest = [np.concatenate([log[f"drone_v{axis}"].to_numpy()[:1],
                               log[f"drone_v{axis}"].to_numpy()]) for axis in "xy"]
    jerk = sum(jerk_rms(v, dt) ** 2 for v in at_rest)
    after_start = tracking_metrics(log.iloc[1:].reset_index(drop=True),
                                   distance=cfg.sim.desired_distance)
    assert len(log) == 3 * 12 + 1 and jitter > 0.01 and jerk > 1.0
    assert mean["Rjitter"] == pytest.approx(jitter, rel=1e-9)
    assert mean["Rjerk"] == pytest.approx(jerk, rel=1e-9)
    assert mean["Rx"] == pytest.approx(after_start["Xdif"], rel=1e-9)
    assert mean["Ry"] == pytest.approx(after_start["Ydif"], rel=1e-9)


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
