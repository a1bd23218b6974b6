"""The target car: a kinematic multibody (body, cabin, roof, four wheels) placed along its path.

The car has no collision shape and no mass: its motion is prescribed by `CarPath`, exactly as in
the paper's scripted trajectories, so physics never perturbs it.

`car_parts` is the one description of the car's shape: `Vehicle` builds the PyBullet body from
it, and `car_points` samples its surface for the projected box of the training fast path
(`perception/projected.py`), so a change of shape moves both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from vtd3.config import VehicleParams
from vtd3.sim.trajectories import CarPose

WHEEL_RADIUS_FRACTION = 0.22  # of the car height
CABIN_COLOR = [0.15, 0.18, 0.22, 1.0]
WHEEL_COLOR = [0.05, 0.05, 0.05, 1.0]
WHEEL_RIM_POINTS = 16  # points on each rim circle when a wheel is sampled for projection


@dataclass(frozen=True)
class Part:
    """One visual shape of the car, in the car frame (x ahead, z up from the ground).

    `kind` is "box" (half extents `half`) or "wheel" (a cylinder whose axis is the car's y:
    radius half[0], half length half[1]).
    """

    kind: str
    centre: tuple[float, float, float]
    half: tuple[float, float, float]
    color: str  # "paint", "cabin" or "wheel"


def car_parts(params: VehicleParams) -> list[Part]:
    """The body, cabin, roof and four wheels of a car of `params`' size."""
    L, W, H = params.length, params.width, params.height
    r = WHEEL_RADIUS_FRACTION * H
    body_h = 0.55 * H - r / 2  # lower body from wheel centre height up
    cabin_h = H - (r + body_h)
    body_z = r + body_h / 2
    wx, wy = 0.32 * L, W / 2 - 0.1 * W
    return [
        Part("box", (0.0, 0.0, body_z), (L / 2, W / 2, body_h / 2), "paint"),
        Part("box", (-0.05 * L, 0.0, body_z + body_h / 2 + cabin_h / 2),
             (0.27 * L, 0.45 * W, cabin_h / 2), "cabin"),
        Part("box", (-0.05 * L, 0.0, body_z + body_h / 2 + cabin_h), (0.2 * L, 0.42 * W, 0.02),
             "paint"),
        *[Part("wheel", (sx * wx, sy * wy, r), (r, 0.125 * W, r), "wheel")
          for sx in (1, -1) for sy in (1, -1)],
    ]


def car_points(params: VehicleParams) -> np.ndarray:
    """(N, 3) points in the car frame whose image extremes are the car's: every box corner and
    the rim circles of every wheel. The box of their projection is the box of the car's pixels
    (up to the rasteriser's rounding) whenever nothing hides the car."""
    points = []
    angles = np.linspace(0.0, 2 * math.pi, WHEEL_RIM_POINTS, endpoint=False)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    for part in car_parts(params):
        centre = np.array(part.centre)
        if part.kind == "box":
            points.append(centre + signs * np.array(part.half))
        else:
            radius, half_length = part.half[0], part.half[1]
            for side in (-1.0, 1.0):
                rim = np.stack([radius * np.cos(angles), np.full_like(angles, side * half_length),
                                radius * np.sin(angles)], axis=1)
                points.append(centre + rim)
    return np.concatenate(points)


def car_to_world(points: np.ndarray, pose: CarPose) -> np.ndarray:
    """Car-frame points at `pose` in world coordinates (the car stands on the ground, z = 0)."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return points @ R.T + np.array([pose.x, pose.y, 0.0])


class Vehicle:
    """A car-shaped body whose local +x is its heading."""

    def __init__(self, client: int, params: VehicleParams) -> None:
        self.client = client
        color = [*params.color, 1.0]
        rgba = {"paint": color, "cabin": CABIN_COLOR, "wheel": WHEEL_COLOR}
        base, *links = car_parts(params)
        wheel_orn = p.getQuaternionFromEuler([1.5708, 0, 0])  # as the first renders had it

        def shape(part: Part) -> int:
            if part.kind == "box":
                return p.createVisualShape(p.GEOM_BOX, halfExtents=list(part.half),
                                           rgbaColor=rgba[part.color], physicsClientId=client)
            return p.createVisualShape(p.GEOM_CYLINDER, radius=part.half[0],
                                       length=2 * part.half[1], rgbaColor=rgba[part.color],
                                       physicsClientId=client)

        self._base_z = base.centre[2]
        offsets = [[part.centre[0], part.centre[1], part.centre[2] - self._base_z]
                   for part in links]
        self.uid = p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=shape(base),
            basePosition=[0, 0, self._base_z],
            linkMasses=[0] * len(links),
            linkCollisionShapeIndices=[-1] * len(links),
            linkVisualShapeIndices=[shape(part) for part in links],
            linkPositions=offsets,
            linkOrientations=[wheel_orn if part.kind == "wheel" else [0, 0, 0, 1]
                              for part in links],
            linkInertialFramePositions=[[0, 0, 0]] * len(links),
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * len(links),
            linkParentIndices=[0] * len(links),
            linkJointTypes=[p.JOINT_FIXED] * len(links),
            linkJointAxis=[[0, 0, 1]] * len(links),
            physicsClientId=client,
        )
        self.color = color

    def place(self, pose: CarPose) -> None:
        orn = p.getQuaternionFromEuler([0, 0, pose.yaw])
        p.resetBasePositionAndOrientation(
            self.uid, [pose.x, pose.y, self._base_z], orn, physicsClientId=self.client
        )

    def set_color(self, rgb: tuple[float, float, float]) -> None:
        """Repaint the body (dataset rendering varies the car's colour)."""
        for link in (-1, 1):  # body and roof share the paint
            p.changeVisualShape(self.uid, link, rgbaColor=[*rgb, 1.0], physicsClientId=self.client)
