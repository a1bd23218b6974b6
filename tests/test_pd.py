"""PD baseline and the state of Section 3.4.3."""

from __future__ import annotations

import numpy as np
import pytest

from vtd3.config import PDParams
from vtd3.control.pd import PDController
from vtd3.perception.state import StateReference
from vtd3.sim.camera import Box


def test_state_is_normalised_offset_and_area():
    ref = StateReference(x_des=320.0, S_des=400.0)
    s1, s2 = ref.state(Box(340.0, 100.0, 360.0, 110.0))  # centre 350, area 200
    assert s1 == pytest.approx(30 / 320)
    assert s2 == pytest.approx(-0.5)


def pd(kp=(20.0, 20.0), kd=(0.0, 0.0), lost="hover", beta=(0.0, 0.0)):
    return PDController(PDParams(kp=kp, kd=kd, lost_target=lost, beta=beta), 0.3, 6.0)


def test_pd_moves_toward_the_car_and_saturates():
    c = pd()
    # Car right of centre and too far (box too small): +x and +y.
    assert c.act((0.1, -0.1)) == pytest.approx([2.0, 2.0])
    assert c.act((1.0, -2.0)) == pytest.approx([6.0, 6.0])
    assert c.act((-1.0, 2.0)) == pytest.approx([-6.0, -6.0])


def test_pd_derivative_is_backward_difference_over_the_period():
    c = pd(kp=(0.0, 0.0), kd=(3.0, 3.0))
    assert c.act((0.0, 0.0)) == pytest.approx([0.0, 0.0])
    assert c.act((0.03, 0.03)) == pytest.approx([0.3, -0.3])  # 3 * 0.03 / 0.3


@pytest.mark.parametrize(("lost", "expected"), [("hover", [0.0, 0.0]), ("hold", [2.0, 2.0])])
def test_no_target_behaviour(lost, expected):
    c = pd(lost=lost)
    c.act((0.1, -0.1))
    np.testing.assert_allclose(c.act(None), expected)
    # The derivative restarts after a loss instead of differencing across the gap.
    c2 = pd(kp=(0.0, 0.0), kd=(3.0, 3.0), lost=lost)
    c2.act((0.0, 0.0))
    c2.act(None)
    assert c2.act((0.5, 0.5)) == pytest.approx([0.0, 0.0])


def test_low_pass_blends_the_last_command_into_pds_per_axis():
    """beta (0.5, 0): x flies half the last command and half PD's, y PD's own."""
    c = pd(beta=(0.5, 0.0))
    assert c.act((0.1, -0.1)) == pytest.approx([1.0, 2.0])  # from rest: 0.5 x 0 + 0.5 x 2
    assert c.act((0.1, -0.1)) == pytest.approx([1.5, 2.0])  # 0.5 x 1 + 0.5 x 2
    assert c.act((0.1, -0.1)) == pytest.approx([1.75, 2.0])
    # A loss hovers, and the filter goes on from the hover.
    assert c.act(None) == pytest.approx([0.0, 0.0])
    assert c.act((0.1, -0.1)) == pytest.approx([1.0, 2.0])

