"""The target car: a kinematic multibody (body, cabin, four wheels) placed along its path.

The car has no collision shape and no mass: its motion is prescribed by `CarPath`, exactly as in
the paper's scripted trajectories, so physics never perturbs it.
"""

from __future__ import annotations

import pybullet as p

from vtd3.config import VehicleParams
from vtd3.sim.trajectories import CarPose

WHEEL_RADIUS_FRACTION = 0.22  # of the car height
CABIN_COLOR = [0.15, 0.18, 0.22, 1.0]
WHEEL_COLOR = [0.05, 0.05, 0.05, 1.0]


class Vehicle:
    """A car-shaped body whose local +x is its heading."""

    def __init__(self, client: int, params: VehicleParams) -> None:
        self.client = client
        L, W, H = params.length, params.width, params.height
        r = WHEEL_RADIUS_FRACTION * H
        body_h = 0.55 * H - r / 2  # lower body from wheel centre height up
        cabin_h = H - (r + body_h)
        color = [*params.color, 1.0]

        def box(half: list[float], rgba: list[float]) -> int:
            return p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba,
                                       physicsClientId=client)

        body = box([L / 2, W / 2, body_h / 2], color)
        cabin = box([0.27 * L, 0.45 * W, cabin_h / 2], CABIN_COLOR)
        roof = box([0.2 * L, 0.42 * W, 0.02], color)
        wheel = p.createVisualShape(p.GEOM_CYLINDER, radius=r, length=0.25 * W,
                                    rgbaColor=WHEEL_COLOR, physicsClientId=client)
        wheel_orn = p.getQuaternionFromEuler([1.5708, 0, 0])
        wx, wy = 0.32 * L, W / 2 - 0.1 * W
        links = [
            (cabin, [-0.05 * L, 0, body_h / 2 + cabin_h / 2], [0, 0, 0, 1]),
            (roof, [-0.05 * L, 0, body_h / 2 + cabin_h], [0, 0, 0, 1]),
            *[(wheel, [sx * wx, sy * wy, -body_h / 2], wheel_orn)
              for sx in (1, -1) for sy in (1, -1)],
        ]
        self._base_z = r + body_h / 2
        self.uid = p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=body,
            basePosition=[0, 0, self._base_z],
            linkMasses=[0] * len(links),
            linkCollisionShapeIndices=[-1] * len(links),
            linkVisualShapeIndices=[v for v, _, _ in links],
            linkPositions=[pos for _, pos, _ in links],
            linkOrientations=[orn for _, _, orn in links],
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
