"""The reward of Section 3.4.4, Eqs. (9)-(12), and the dense form: one test per term."""

from __future__ import annotations

import pytest

from vtd3.config import RewardParams
from vtd3.rl.reward import TrackingReward

MAX = 6.0  # m/s


def reward(weights=(1.0, 1.0, 1.0), unit=1.0, stability_axes="any", form="paper",
           dense_weights=(1.0, 1.0)) -> TrackingReward:
    return TrackingReward(RewardParams(weights=weights, unit=unit, far_state=1.5,
                                       fast_fraction=0.9, near_s1=0.015, near_s2=0.02,
                                       still_speed=0.1, stability_axes=stability_axes,
                                       form=form, dense_weights=dense_weights,
                                       lost_target=-250.0), MAX)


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
    terms = r([0.3, -0.2], [0.0, 0.0], [0.0, 0.05], [0.01, -0.1])
    assert terms.Rs == pytest.approx(0.29 + 0.1)
    assert terms.Rspeed == -1.0
    assert terms.Rstability == -1.0  # the state the command was chosen in is off target
    assert terms.total == pytest.approx(10 * 0.39 - 0.5 - 2.0)


def test_error_term_is_the_mean_magnitude_with_s2_capped_at_one():
    r = reward()
    assert r.error([0.0, 0.0]) == 0.0
    assert r.error([-0.2, 0.1]) == pytest.approx(-0.15)
    assert r.error([0.2, -0.1]) == pytest.approx(-0.15)  # on magnitudes
    assert r.error([1.0, 3.0]) == pytest.approx(-1.0)  # a car far too near costs at most 1


def test_change_term_is_the_squared_change_of_command_in_units_of_max():
    r = reward()
    assert r.change([3.0, -3.0], [3.0, -3.0]) == 0.0
    # (0.5 Max -> -0.5 Max) on x: a change of 1 in units of Max, squared, over 8.
    assert r.change([3.0, 0.0], [-3.0, 0.0]) == pytest.approx(-1.0 / 8)
    # Its largest: full speed one way to full speed the other on both axes.
    assert r.change([6.0, 6.0], [-6.0, -6.0]) == pytest.approx(-1.0)


def test_dense_total_weighs_error_and_change_and_ignores_the_paper_weights():
    r = reward(weights=(100.0, 5.0, 5.0), form="dense", dense_weights=(2.0, 0.5))
    terms = r([0.3, -0.2], [0.0, 0.0], [3.0, 0.0], [0.1, -0.3])
    assert terms.Rerror == pytest.approx(-0.2)
    assert terms.Rchange == pytest.approx(-0.25 / 8)
    assert terms.total == pytest.approx(2.0 * -0.2 + 0.5 * -0.25 / 8)
    # The paper's terms are still computed (and logged) beside it.
    assert terms.Rs == pytest.approx(0.5 - 0.4)
