"""The reward of Section 3.4.4, Eqs. (9)-(12): one test per term, on magnitudes."""

from __future__ import annotations

import pytest

from vtd3.config import RewardParams
from vtd3.control.reward import TrackingReward

MAX = 6.0  # m/s


def reward(weights=(1.0, 1.0, 1.0), unit=1.0, stability_axes="any") -> TrackingReward:
    return TrackingReward(RewardParams(weights=weights, unit=unit, far_state=1.5,
                                       fast_fraction=0.9, near_s1=0.015, near_s2=0.02,
                                       still_speed=0.1, stability_axes=stability_axes,
                                       lost_target=-50.0), MAX)


def test_distance_term_pays_progress_on_magnitudes():
    r = reward()
    # Eq. (10): (|s1,t-1| - |s1,t|) + (|s2,t-1| - |s2,t|).
    assert r.distance([0.4, -0.3], [0.1, -0.2]) == pytest.approx(0.3 + 0.1)
    # Crossing the target counts the magnitude: -0.1 is as far as +0.1.
    assert r.distance([0.1, 0.0], [-0.1, 0.0]) == pytest.approx(0.0)
    assert r.distance([0.0, 0.2], [0.0, -0.5]) == pytest.approx(-0.3)


def test_speed_term_pays_full_speed_only_when_far():
    r = reward(unit=2.0)
    fast = 0.9 * MAX + 0.01
    # Eq. (11): |s| > 1.5 on an axis and that axis commanded over 0.9 Max -> +v.
    assert r.speed([0.0, 2.0], [0.0, -fast]) == 2.0
    assert r.speed([-1.6, 0.0], [fast, 0.0]) == 2.0
    # Far but slow, fast but near, or far on one axis and fast on the other -> -v.
    assert r.speed([0.0, 2.0], [0.0, 0.9 * MAX - 0.01]) == -2.0
    assert r.speed([0.0, 1.4], [fast, fast]) == -2.0
    assert r.speed([0.0, 2.0], [fast, 0.0]) == -2.0


def test_stability_term_pays_being_still_on_target():
    r = reward(unit=0.5)
    # Eq. (12): |s1| < 0.015 with |vx| < 0.1, or |s2| < 0.02 with |vy| < 0.1 -> +v.
    assert r.stability([0.01, 0.5], [-0.05, 6.0]) == 0.5
    assert r.stability([0.5, -0.019], [6.0, 0.09]) == 0.5
    # On target but moving, or still but off target, or on target on the other axis -> -v.
    assert r.stability([0.01, 0.5], [0.2, 0.0]) == -0.5
    assert r.stability([0.02, 0.03], [0.0, 0.0]) == -0.5
    assert r.stability([0.01, 0.5], [6.0, 0.0]) == -0.5


def test_stability_per_axis_pays_half_for_each_settled_axis():
    r = reward(unit=0.5, stability_axes="each")
    assert r.stability([0.01, 0.01], [0.05, -0.05]) == 0.5  # both on target and still
    assert r.stability([0.01, 0.5], [-0.05, 6.0]) == 0.0  # one of two
    assert r.stability([0.5, 0.01], [0.0, 0.2]) == -0.5  # neither


def test_total_is_the_weighted_sum():
    r = reward(weights=(10.0, 0.5, 2.0))
    terms = r([0.3, -0.2], [0.0, 0.05], [0.01, -0.1])
    assert terms.Rs == pytest.approx(0.29 + 0.1)
    assert terms.Rspeed == -1.0
    assert terms.Rstability == -1.0  # the state the command was chosen in is off target
    assert terms.total == pytest.approx(10 * 0.39 - 0.5 - 2.0)
