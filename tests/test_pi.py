"""The velocity-form PI (control/pi.py): its recursion by hand, the ramp of a constant error,
clipping without windup, the lost-target policies, Ki = 0 as a P on the state's change, the
config and the controller built by name, and, in the loop, the lag it removes behind a car at
constant speed that PD keeps."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import config_with

from vtd3.analysis.front import fly_point
from vtd3.analysis.metrics import tracking_metrics
from vtd3.config import ConfigError, PIParams
from vtd3.control.pd import PDController
from vtd3.control.pi import PIController
from vtd3.loop.evaluation import make_controller, make_perception
from vtd3.loop.rollout import run_rollout

T, MAX = 0.3, 6.0


def pi(kp=(20.0, 20.0), ki=(5.0, 5.0), lost="hover"):
    return PIController(PIParams(kp=kp, ki=ki, lost_target=lost), T, MAX)


def test_the_recursion_by_hand():
    """a_t = a_t-1 + ki s_t T + kp (s_t - s_t-1), vx on +s1 and vy on -s2; the first step
    after a reset adds the integral term alone."""
    c = pi()
    assert c.act((0.1, -0.1)) == pytest.approx([0.15, 0.15])  # 5 x 0.1 x 0.3
    # 0.15 + 5 x 0.2 x 0.3 + 20 x 0.1 on both axes.
    assert c.act((0.2, -0.2)) == pytest.approx([2.45, 2.45])
    # x: 2.45 + 0.15 - 20 x 0.1; y: 2.45 + 0 - 20 x 0.2 (s2 rose by 0.2: back off).
    assert c.act((0.1, 0.0)) == pytest.approx([0.6, -1.55])
    c.reset()
    assert c.act((0.1, -0.1)) == pytest.approx([0.15, 0.15])


def test_a_constant_error_ramps_the_command_by_ki_s_t_a_step():
    c = pi(ki=(5.0, 2.0))
    commands = np.array([c.act((0.2, 0.4)) for _ in range(5)])
    np.testing.assert_allclose(np.diff(commands, axis=0), [[0.3, -0.24]] * 4)
    np.testing.assert_allclose(commands[-1], [1.5, -1.2])  # five steps of 5 x 0.2 x 0.3


def test_the_clipped_command_is_the_integral_so_it_leaves_the_limit_at_once():
    """Ten steps of s1 = 1 would integrate to 15 m/s; the command stops at 6, so the first
    step of the opposite sign brings it below the limit (an integrator of s alone would still
    hold 14.85)."""
    c = pi(kp=(0.0, 0.0))
    commands = [c.act((1.0, -1.0)) for _ in range(10)]
    np.testing.assert_allclose(commands[:5], [[1.5, 1.5], [3.0, 3.0], [4.5, 4.5], [6.0, 6.0],
                                              [6.0, 6.0]])
    assert c.act((-0.1, 0.1)) == pytest.approx([5.85, 5.85])
    # With kp, a falling error already lowers the saturated command: 6 + 1.35 - 20 x 0.1.
    c = pi()
    for _ in range(10):
        c.act((1.0, -1.0))
    assert c.act((0.9, -0.9)) == pytest.approx([5.35, 5.35])
    assert c.act((-5.0, 5.0)) == pytest.approx([-MAX, -MAX])


@pytest.mark.parametrize(("lost", "held", "back"), [("hover", [0.0, 0.0], [0.75, 0.75]),
                                                     ("hold", [2.45, 2.45], [3.2, 3.2])])
def test_a_lost_target_hovers_or_holds_and_the_change_restarts(lost, held, back):
    c = pi(lost=lost)
    c.act((0.1, -0.1))
    c.act((0.2, -0.2))
    np.testing.assert_allclose(c.act(None), held)
    np.testing.assert_allclose(c.act(None), held)
    # Seen again at 0.5: the integral term 5 x 0.5 x 0.3 alone, no kp x 0.3 jump across the gap.
    assert c.act((0.5, -0.5)) == pytest.approx(back)


def test_without_ki_it_is_a_p_on_the_states_change():
    """Ki = 0: a_t = kp (s_t - s_0), the same signs as PD's, wherever it does not clip."""
    states = np.random.default_rng(0).uniform(-0.1, 0.1, size=(30, 2))
    c = pi(kp=(20.0, 12.0), ki=(0.0, 0.0))
    commands = np.array([c.act(tuple(s)) for s in states])
    np.testing.assert_allclose(commands, (states - states[0]) * [20.0, -12.0], atol=1e-12)


def test_pi_is_in_the_schema_but_not_in_the_study():
    cfg = config_with(controllers=["pd", "pi"])
    assert cfg.controllers == ("pd", "pi")
    assert cfg.pi == PIParams(kp=(20.0, 20.0), ki=(5.0, 5.0), lost_target="hover")
    assert "pi" not in config_with().controllers
    with pytest.raises(ConfigError, match="pi/ki"):
        config_with(pi={"ki": [5.0, -1.0]})


def test_make_controller_builds_the_configs_pi():
    cfg = config_with(pi={"kp": [10.0, 20.0], "ki": [2.0, 4.0], "lost_target": "hold"})
    act = make_controller(cfg, "pi", {})
    assert act((0.1, -0.1)) == pytest.approx([0.06, 0.12])  # ki s T: 2 x 0.1 x 0.3, 4 x ...
    assert act((0.2, -0.1)) == pytest.approx([0.06 + 0.12 + 1.0, 0.24])
    assert act(None) == pytest.approx([1.18, 0.24])  # hold


def test_in_the_loop_pi_removes_the_lag_pd_keeps_behind_a_car_at_constant_speed():
    """The car drives 60 m along +x (4.8 m/s at cruise, from t = 4 s to 12.5 s) with exact
    boxes. PD (kp 20, about 0.87 m/s per metre at 40 m) must trail it by about v / kp = 5.5 m
    to fly its speed; PI of the same kp closes that lag, and errs less over the leg though it
    overshoots once the car stops."""
    cfg = config_with(camera={"width": 320, "height": 180},
                      trajectories={"leg": {"waypoints": [[30, 100], [90, 100]]}},
                      evaluate=["leg"], heldout=[])
    perception = make_perception(cfg, "oracle", {})
    period, speed = cfg.sim.control_period_s, cfg.sim.max_speed
    lag, xdif = {}, {}
    for name, controller in (("pd", PDController(cfg.pd, period, speed)),
                             ("pi", PIController(cfg.pi, period, speed))):
        log = run_rollout(cfg, "leg", controller.act, perception, seed=0, progress=False)
        cruise = log[(log["t"] >= 8.0) & (log["t"] <= 12.5)]
        lag[name] = float((cruise["vehicle_x"] - cruise["drone_x"]).mean())
        xdif[name] = tracking_metrics(log, cfg.sim.desired_distance,
                                      cfg.px4.altitude_sp)["Xdif"]
    assert 4.5 < lag["pd"] < 6.0
    assert abs(lag["pi"]) < 1.0
    assert xdif["pi"] < 0.7 * xdif["pd"]
    # A PI member of a family flies as the pi controller does, its point naming kp and ki.
    point = fly_point(cfg, cfg.pi, ["leg"], perception, seed=0)
    assert set(point) == {"kp", "ki", "seed", "metrics"} and point["ki"] == [5.0, 5.0]
    assert point["metrics"]["leg"]["Xdif"] == pytest.approx(xdif["pi"])
