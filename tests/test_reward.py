"""The reward of Section 3.4.4, Eqs. (9)-(12), the dense form and the privileged one: one test
per term, with numbers worked by hand."""

from __future__ import annotations

import numpy as np
import pytest

from vtd3.config import RewardParams
from vtd3.rl.reward import StepTrack, TrackingReward

MAX = 6.0  # m/s
D = 40.0  # m, the following distance
DT = 0.1  # s, the log period


def reward(weights=(1.0, 1.0, 1.0), unit=1.0, stability_axes="any", form="paper",
           dense_weights=(1.0, 1.0), change_weights=None, change_of="command",
           max_acceleration=10.0, privileged_weights=(0.025, 0.025)) -> TrackingReward:
    return TrackingReward(RewardParams(weights=weights, unit=unit, far_state=1.5,
                                       fast_fraction=0.9, near_s1=0.015, near_s2=0.02,
                                       still_speed=0.1, stability_axes=stability_axes,
                                       form=form, dense_weights=dense_weights,
                                       change_weights=change_weights, change_of=change_of,
                                       max_acceleration=max_acceleration,
                                       privileged_weights=privileged_weights,
                                       lost_target=-250.0), MAX, D)


def track(vx=(0.0,) * 5, vy=(0.0,) * 5, gap=((0.0, D),) * 3) -> StepTrack:
    """A step's measurements: the velocity before the step, at its three log samples and at its
    end; the car minus the drone at the three samples after the command was set."""
    return StepTrack(np.array([vx, vy], dtype=float).T, np.array(gap, dtype=float), DT)


STILL = track()  # hovering 40 m straight behind the car: every measured term is zero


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
    terms = r([0.3, -0.2], [0.0, 0.0], [0.0, 0.05], [0.01, -0.1], STILL)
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
    assert r.change([3.0, -3.0], [3.0, -3.0]).tolist() == [0.0, 0.0]
    # (0.5 Max -> -0.5 Max) on x: a change of 1 in units of Max, squared, over 8.
    assert r.change([3.0, 0.0], [-3.0, 0.0]) == pytest.approx([1.0 / 8, 0.0])
    # Its largest: full speed one way to full speed the other on both axes, 1/2 each.
    assert r.change([6.0, 6.0], [-6.0, -6.0]) == pytest.approx([0.5, 0.5])


def test_dense_total_weighs_error_and_change_and_ignores_the_paper_weights():
    r = reward(weights=(100.0, 5.0, 5.0), form="dense", dense_weights=(2.0, 0.5))
    terms = r([0.3, -0.2], [0.0, 0.0], [3.0, 0.0], [0.1, -0.3], STILL)
    assert terms.Rerror == pytest.approx(-0.2)
    assert terms.Rchange == pytest.approx(-0.25 / 8)
    assert terms.total == pytest.approx(2.0 * -0.2 + 0.5 * -0.25 / 8)
    # The paper's terms are still computed (and logged) beside it.
    assert terms.Rs == pytest.approx(0.5 - 0.4)


def test_jitter_is_the_mean_square_change_of_the_measured_velocity_per_log_period():
    """Rjitter on the differences JvX and JvY take: those ending at the step's three samples
    after its start (the sample before the step is not among them)."""
    r = reward()
    t = track(vx=(9.0, 1.0, 1.2, 1.0, 1.3), vy=(0.0, 0.0, -0.1, -0.2, -0.3))
    # x: changes 0.2, -0.2, 0.3 -> (0.04 + 0.04 + 0.09) / 3; y: three of -0.1 -> 0.01.
    assert r.jitter(t) == pytest.approx([0.17 / 3, 0.01])
    # A change beyond A dt = 1 m/s in a log period counts as 1 m/s: (4 + 0 + 0) / 3 -> 1 / 3.
    assert r.jitter(track(vx=(0.0, 0.0, 2.0, 2.0, 2.0))) == pytest.approx([1.0 / 3, 0.0])
    assert r.jitter(STILL).tolist() == [0.0, 0.0]


def test_jerk_is_the_mean_square_second_difference_over_dt_squared():
    """Rjerk on the second differences JrmsX and JrmsY take, centred on the step's start and
    its next two samples, so the one across the command change counts."""
    r = reward()
    # x: velocities 0, 0, 0.1, 0.1, 0.1 -> second differences 0.1, -0.1, 0 over 0.01 s^2:
    # 10, -10, 0 m/s^3 -> (100 + 100 + 0) / 3. y: a constant acceleration has no jerk.
    t = track(vx=(0.0, 0.0, 0.1, 0.1, 0.1), vy=(-0.2, -0.1, 0.0, 0.1, 0.2))
    assert r.jerk(t) == pytest.approx([200.0 / 3, 0.0])
    # A second difference of 4 m/s (400 m/s^3) is priced as 2 A / dt = 200 m/s^3.
    assert r.jerk(track(vx=(0.0, 0.0, 4.0, 4.0, 4.0))) == pytest.approx(
        [(200.0**2 + 200.0**2) / 3, 0.0])


def test_offsets_are_the_metres_of_xdif_and_ydif_clipped_at_the_following_distance():
    r = reward()
    # gap = car minus drone: x 1, -2, 3 m -> Xdif 2 m; y 38, 43, 40 m -> |y - 40| 2, 3, 0.
    t = track(gap=((1.0, 38.0), (-2.0, 43.0), (3.0, 40.0)))
    assert r.offsets(t) == pytest.approx([2.0, 5.0 / 3])
    # Beyond D = 40 m an error counts as 40 m: x 50 m, y 100 m ahead (60 m too far).
    assert r.offsets(track(gap=((50.0, 100.0),) * 3)) == pytest.approx([D, D])


def test_every_step_logs_the_measured_terms_summed_over_both_axes():
    r = reward()
    t = track(vx=(0.0, 0.0, 0.1, 0.1, 0.1), vy=(0.0, 0.0, 0.1, 0.1, 0.1),
              gap=((1.0, 38.0), (-2.0, 43.0), (3.0, 40.0)))
    terms = r([0.3, -0.2], [0.0, 0.0], [3.0, 0.0], [0.1, -0.3], t)
    assert terms.Rjitter == pytest.approx(-2 * 0.01 / 3)  # one change of 0.1 m/s per axis
    assert terms.Rjerk == pytest.approx(-2 * 200.0 / 3)
    assert (terms.Rx, terms.Ry) == pytest.approx((-2.0, -5.0 / 3))
    # The paper form pays none of them.
    assert terms.total == pytest.approx(terms.Rs + terms.Rspeed + terms.Rstability)


def test_per_axis_change_weights_weigh_x_and_y_apart():
    """change_weights (Wc_x, Wc_y) = (4, 0.5): a change of 0.5 Max on x and 1 Max on y costs
    4 x 0.25 / 8 + 0.5 x 1 / 8 = 0.1875; null weighs both by dense_weights' Wc."""
    state = [0.1, -0.3]  # Rerror -0.2
    per_axis = reward(form="dense", dense_weights=(2.0, 9.0), change_weights=(4.0, 0.5))
    terms = per_axis([0.3, -0.2], [0.0, 0.0], [3.0, -6.0], state, STILL)
    assert terms.Rchange == pytest.approx(-(0.25 + 1.0) / 8)  # logged unweighted, both axes
    assert terms.total == pytest.approx(2.0 * -0.2 - 0.1875)
    same = reward(form="dense", dense_weights=(2.0, 9.0))
    assert same([0.3, -0.2], [0.0, 0.0], [3.0, -6.0], state, STILL).total == pytest.approx(
        2.0 * -0.2 - 9.0 * 1.25 / 8)


@pytest.mark.parametrize(("change_of", "cost"), [
    ("command", 0.25 / 8 + 1.0 / 8),  # a change of 0.5 Max on x, 1 Max on y
    ("velocity", 0.01 / 3 + 0.04 / 3),  # one change of 0.1 m/s on x, of 0.2 m/s on y
    ("acceleration", 200.0 / 3 + 800.0 / 3),  # 10, -10 m/s^3 on x; 20, -20 on y
])
def test_change_of_picks_the_change_term_the_dense_form_pays(change_of, cost):
    r = reward(form="dense", dense_weights=(2.0, 0.5), change_of=change_of)
    t = track(vx=(0.0, 0.0, 0.1, 0.1, 0.1), vy=(0.0, 0.0, 0.2, 0.2, 0.2))
    terms = r([0.3, -0.2], [0.0, 0.0], [3.0, -6.0], [0.1, -0.3], t)
    assert terms.total == pytest.approx(2.0 * -0.2 - 0.5 * cost)


def test_privileged_total_pays_metres_and_the_change_in_the_metrics_units():
    """Wx Rx + Wy Ry + Wc_x C_x + Wc_y C_y: Xdif 2 m and Ydif 5/3 m of the step at 0.5 and
    0.3 per metre, the velocity jitter (0.01 / 3 and 0.04 / 3 (m/s)^2) at 30 and 3."""
    r = reward(form="privileged", privileged_weights=(0.5, 0.3), change_of="velocity",
               change_weights=(30.0, 3.0), weights=(100.0, 5.0, 5.0), dense_weights=(7.0, 7.0))
    t = track(vx=(0.0, 0.0, 0.1, 0.1, 0.1), vy=(0.0, 0.0, 0.2, 0.2, 0.2),
              gap=((1.0, 38.0), (-2.0, 43.0), (3.0, 40.0)))
    terms = r([0.3, -0.2], [0.0, 0.0], [3.0, -6.0], [0.1, -0.3], t)
    assert terms.total == pytest.approx(-(0.5 * 2.0 + 0.3 * 5.0 / 3 + 30 * 0.01 / 3
                                          + 3 * 0.04 / 3))
    # The box's terms are logged beside it and paid nothing.
    assert terms.Rerror == pytest.approx(-0.2)


def test_defaults_pay_the_dense_reward_as_before():
    """Null change_weights and change_of command: We Rerror + Wc Rchange with Rchange the
    negated sum of the squared changes over 8, to the bit, whatever the measured terms say."""
    r = reward(form="dense", dense_weights=(0.7, 3.3))
    shaky = track(vx=(0.0, 0.5, -0.5, 0.5, -0.5), gap=((7.0, 12.0),) * 3)
    prev_command, command = np.array([1.3, -2.1]), np.array([-0.4, 2.9])
    terms = r([0.3, -0.2], prev_command, command, [0.1, -0.3], shaky)
    step = (command - prev_command) / MAX
    Rchange = -float(np.sum(np.clip(step, -2.0, 2.0) ** 2)) / 8.0
    assert terms.Rchange == Rchange
    assert terms.total == 0.7 * (-0.5 * (0.1 + 0.3)) + 3.3 * Rchange
