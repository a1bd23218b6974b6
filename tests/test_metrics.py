"""The five metrics of Section 4.3.2 on signals whose answer is known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT

from vtd3.analysis.metrics import (
    CAR_METRICS,
    METRICS,
    car_smoothness,
    command_diagnostics,
    jerk_rms,
    read_rollout_log,
    sign_flips,
    tracking_metrics,
    velocity_jitter,
)

DT = 0.1


def log(n: int = 2001, **columns: np.ndarray) -> pd.DataFrame:
    t = np.arange(n) * DT
    base = {c: np.zeros(n) for c in ("vehicle_x", "vehicle_y", "drone_x", "drone_vx", "drone_vy")}
    base.update(vehicle_y=np.full(n, 100.0), drone_y=np.full(n, 60.0), drone_z=np.full(n, 4.0))
    base.update(columns)
    return pd.DataFrame({"t": t, **base})


def test_perfect_tracking_scores_zero():
    m = tracking_metrics(log())
    assert set(m) == set(METRICS)
    assert all(v == pytest.approx(0.0) for v in m.values())


def test_position_errors():
    n = 2000  # 200 s: exactly 20 periods of a 10 s sine
    t = np.arange(n) * DT
    m = tracking_metrics(log(n, drone_x=3 * np.sin(2 * np.pi * t / 10), drone_y=np.full(n, 58.0),
                             drone_z=4 + 0.5 * np.where(np.arange(n) % 2, 1, -1)))
    assert m["Xdif"] == pytest.approx(6 / math.pi, rel=1e-3)  # mean |3 sin| = 6 / pi
    assert m["Ydif"] == pytest.approx(2.0)  # 42 m behind: 2 m too far
    assert m["Zdif"] == pytest.approx(0.5)


def test_jitter_of_a_ramp_and_a_sine():
    ramp = 0.3 * np.arange(1000) * DT  # 0.3 m/s^2
    assert velocity_jitter(ramp) == pytest.approx(0.3 * DT)
    assert jerk_rms(ramp, DT) == pytest.approx(0.0, abs=1e-9)
    w = 2 * np.pi / 5.0
    n = 5000  # whole periods
    sine = np.sin(w * np.arange(n + 1) * DT)
    expected = math.sqrt(2) * abs(math.sin(w * DT / 2))
    assert velocity_jitter(sine) == pytest.approx(expected, rel=1e-3)


def test_jerk_of_a_parabola_is_its_constant_second_derivative():
    t = np.arange(500) * DT
    v = 0.5 * 1.7 * t**2  # dv^2/dt^2 = 1.7 m/s^3
    assert jerk_rms(v, DT) == pytest.approx(1.7)
    m = tracking_metrics(log(500, drone_vx=v, drone_vy=-v))
    assert m["JrmsX"] == pytest.approx(1.7)
    assert m["JrmsY"] == pytest.approx(1.7)


def test_rejects_nonuniform_or_short_logs():
    bad = log(10)
    bad.loc[5, "t"] = 0.55
    with pytest.raises(ValueError, match="uniform"):
        tracking_metrics(bad)
    with pytest.raises(ValueError, match="3 rows"):
        tracking_metrics(log(2))


def car_log(vx: np.ndarray, vy: np.ndarray) -> pd.DataFrame:
    """A log whose car drives at (vx[i], vy[i]) from row i to row i + 1, from (30, 100)."""
    def drive(v: np.ndarray, start: float) -> np.ndarray:
        return start + np.concatenate([[0.0], np.cumsum(v) * DT])

    return log(len(vx) + 1, vehicle_x=drive(vx, 30.0), vehicle_y=drive(vy, 100.0))


def test_a_car_at_constant_velocity_leaves_no_jitter_and_no_jerk():
    m = car_smoothness(car_log(np.full(500, 2.5), np.full(500, -1.2)))
    assert tuple(m) == CAR_METRICS
    assert all(v == pytest.approx(0.0, abs=1e-6) for v in m.values())


def test_a_car_alternating_its_speed_jitters_by_the_step():
    vx = np.where(np.arange(400) % 2, 1.4, 1.0)  # 1.0, 1.4, 1.0, ...: every change is 0.4 m/s
    m = car_smoothness(car_log(vx, np.zeros(400)))
    assert m["car_JvX"] == pytest.approx(0.4)
    # v[i+2] - 2 v[i+1] + v[i] = +-0.8 m/s on every step: 0.8 / 0.1^2 = 80 m/s^3.
    assert m["car_JrmsX"] == pytest.approx(80.0)
    assert m["car_JvY"] == pytest.approx(0.0) and m["car_JrmsY"] == pytest.approx(0.0)
    with pytest.raises(ValueError, match="4 rows"):  # three positions give two velocities
        car_smoothness(car_log(vx[:2], np.zeros(2)))


def test_the_published_triangular_car_sets_the_floor_of_its_smoothness():
    published = read_rollout_log(ROOT / "paper" / "results" / "rollouts" / "triangular" / "pd"
                                 / "seed0.csv")
    m = car_smoothness(published)
    assert m["car_JvX"] == pytest.approx(0.055, abs=0.005)
    assert m["car_JvY"] == pytest.approx(0.053, abs=0.005)


def command_log(vx: np.ndarray, vy: np.ndarray, detected=None, visible=None) -> pd.DataFrame:
    """A log with three rows per control step, the command held over each step."""
    n = 3 * len(vx)
    return log(n, cmd_vx=np.repeat(vx, 3), cmd_vy=np.repeat(vy, 3),
               detected=np.ones(n, bool) if detected is None else detected,
               visible_fraction=np.ones(n) if visible is None else visible)


def test_an_alternating_command_chatters_with_every_change_a_flip():
    k = 100
    vx = np.where(np.arange(k) % 2, 1.0, -1.0)  # -1, +1, -1, ...: changes of 2 m/s
    vy = np.linspace(0.0, 3.0, k)  # a smooth ramp: small changes, never a flip
    d = command_diagnostics(command_log(vx, vy), rows_per_step=3)
    assert d["chatter_x"] == pytest.approx(2.0)
    assert d["flips_x"] == 1.0
    assert d["chatter_y"] == pytest.approx(3.0 / (k - 1))
    assert d["flips_y"] == 0.0
    assert sign_flips(np.zeros(5)) != sign_flips(np.zeros(5))  # NaN: nothing changed


def test_seen_visible_does_not_count_what_a_wall_hides():
    k = 10
    n = 3 * k
    hidden = np.arange(n) < 9  # the first 9 rows behind a wall, and unseen
    d = command_diagnostics(command_log(np.zeros(k), np.zeros(k), detected=~hidden,
                                        visible=np.where(hidden, 0.0, 1.0)), rows_per_step=3)
    assert d["seen"] == pytest.approx(21 / 30)
    assert d["seen_visible"] == 1.0
