"""The car's motion along a waypoint path (paper Section 4.3.1).

Each segment between two waypoints takes the same time (16.5 s in the paper) in three phases:
uniform acceleration, constant speed and uniform deceleration. Between segments the car stands
still for `pause_s` while it turns to the next heading. The motion is a pure function of time, so
the car is placed kinematically and any instant can be queried without integrating.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vtd3.config import Trajectory, VehicleParams


@dataclass(frozen=True)
class CarPose:
    x: float
    y: float
    yaw: float  # heading, rad from world +x, counter-clockwise
    speed: float


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class CarPath:
    """Time-parametrised pose of the car along a `Trajectory`."""

    def __init__(self, trajectory: Trajectory, params: VehicleParams) -> None:
        pts = trajectory.waypoints
        self.name = trajectory.name
        self._starts = pts[:-1]
        self._ends = pts[1:]
        legs = list(itertools.pairwise(pts))
        self._headings = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in legs]
        self._lengths = [math.dist(a, b) for a, b in legs]
        self._T = params.segment_s
        self._ta = params.accel_s
        self._pause = params.pause_s
        # Distance s(t) of the trapezoid: a*ta^2/2 + v*(T - 2 ta) + a*ta^2/2 = L with v = a*ta.
        self._cruise = [length / (self._T - self._ta) for length in self._lengths]

    @property
    def duration(self) -> float:
        """From the start to the end of the last segment (no pause after it)."""
        n = len(self._lengths)
        return n * self._T + (n - 1) * self._pause

    def max_speed(self) -> float:
        return max(self._cruise)

    def _distance(self, tau: float, v: float) -> tuple[float, float]:
        """Distance covered and speed at time `tau` into a segment of cruise speed `v`."""
        T, ta = self._T, self._ta
        a = v / ta
        if tau <= ta:
            return 0.5 * a * tau**2, a * tau
        if tau <= T - ta:
            return 0.5 * a * ta**2 + v * (tau - ta), v
        rem = T - tau
        return v * (T - ta) - 0.5 * a * rem**2, a * rem

    def pose(self, t: float) -> CarPose:
        period = self._T + self._pause
        t = min(max(t, 0.0), self.duration)
        i = min(int(t // period), len(self._lengths) - 1)
        tau = t - i * period
        (x0, y0), heading = self._starts[i], self._headings[i]
        if tau <= self._T or i == len(self._lengths) - 1:  # the last leg ends with no pause
            s, v = self._distance(min(tau, self._T), self._cruise[i])
            return CarPose(x0 + s * math.cos(heading), y0 + s * math.sin(heading), heading, v)
        # Pause: stand at the segment end and turn smoothly (cosine blend) to the next heading.
        x1, y1 = self._ends[i]
        turn = _wrap(self._headings[i + 1] - heading)
        blend = 0.5 - 0.5 * math.cos(math.pi * (tau - self._T) / self._pause)
        return CarPose(x1, y1, _wrap(heading + blend * turn), 0.0)


def random_waypoints(
    start: CarPose,
    legs: int,
    leg_length: tuple[float, float],
    max_turn: float,
    inside: Callable[[float, float], bool],
    rng: np.random.Generator,
    tries: int = 50,
) -> tuple[tuple[float, float], ...]:
    """A random multi-leg path from `start`: `legs` legs of lengths drawn in `leg_length` (m),
    the first along the start heading, each next one turned by up to `max_turn` (rad) either
    way; every corner satisfies `inside(x, y)` (the ground, less a margin). A corner that would
    leave it is drawn again up to `tries` times, the first leg then in any direction, after
    which the path ends there (so a car placed near the edge may drive fewer legs)."""
    points = [(start.x, start.y)]
    heading = start.yaw
    for leg in range(legs):
        for attempt in range(tries):
            if leg == 0:
                turn = 0.0 if attempt == 0 else rng.uniform(-math.pi, math.pi)
            else:
                turn = rng.uniform(-max_turn, max_turn)
            length = rng.uniform(*leg_length)
            x = points[-1][0] + length * math.cos(heading + turn)
            y = points[-1][1] + length * math.sin(heading + turn)
            if inside(x, y):
                points.append((x, y))
                heading += turn
                break
        else:
            break
    return tuple(points)
