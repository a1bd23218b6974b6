"""The PyBullet scene: ground, occluding walls, the car and the drone, stepped at the physics rate.

One `World` owns one PyBullet DIRECT client, so several worlds (parallel Snakemake jobs, tests)
never share state. Nothing here reads global random state; the ground texture is generated from a
fixed seed so every run renders the same pixels.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import pybullet as p
import pybullet_data

from vtd3.config import CameraParams, DroneParams, VehicleParams, Wall
from vtd3.ground import GROUND_CENTRE
from vtd3.sim.camera import Camera
from vtd3.sim.quadrotor import DroneState, Quadrotor
from vtd3.sim.vehicle import Vehicle


def _ground_texture() -> Path:
    """Write (once per machine) a grass-like noise texture: features for BoT-SORT's optical flow
    and a background the detector must learn to ignore, unlike a flat colour."""
    path = Path(tempfile.gettempdir()) / "vtd3_ground_v1.png"
    if not path.exists():
        import cv2

        rng = np.random.default_rng(12345)
        noise = rng.random((64, 64)).astype(np.float32)
        noise = cv2.resize(noise, (256, 256), interpolation=cv2.INTER_CUBIC)
        fine = rng.random((256, 256)).astype(np.float32)
        shade = np.clip(0.55 * noise + 0.25 * fine + 0.2, 0, 1)
        rgb = np.stack([70 + 60 * shade, 100 + 70 * shade, 50 + 40 * shade], axis=-1)
        tmp = path.with_suffix(f".{os.getpid()}.png")
        cv2.imwrite(str(tmp), rgb.astype(np.uint8)[..., ::-1])
        tmp.replace(path)  # atomic: a parallel job never reads a half-written texture
    return path


class World:
    """Ground, walls, car and drone in one PyBullet client."""

    def __init__(
        self,
        drone: DroneParams,
        vehicle: VehicleParams,
        camera: CameraParams,
        walls: tuple[Wall, ...] = (),
        physics_hz: int = 240,
    ) -> None:
        self.client = p.connect(p.DIRECT)
        self.dt = 1.0 / physics_hz
        p.setGravity(0, 0, -9.81, physicsClientId=self.client)
        p.setTimeStep(self.dt, physicsClientId=self.client)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=self.client)
        self.ground = p.loadURDF(
            "plane.urdf", [*GROUND_CENTRE, 0], useFixedBase=True, physicsClientId=self.client
        )
        tex = p.loadTexture(str(_ground_texture()), physicsClientId=self.client)
        p.changeVisualShape(self.ground, -1, textureUniqueId=tex, physicsClientId=self.client)
        self.walls = [self._add_wall(w) for w in walls]
        self.wall_poses = [p.getBasePositionAndOrientation(w, self.client) for w in self.walls]
        self.vehicle = Vehicle(self.client, vehicle)
        self.drone = Quadrotor(self.client, drone, self.dt)
        self.camera = Camera(self.client, camera)

    def _add_wall(self, wall: Wall) -> int:
        half = [wall.width / 2, wall.thickness / 2, wall.height / 2]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        vis = p.createVisualShape(
            p.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.55, 0.55, 1],
            physicsClientId=self.client,
        )
        return p.createMultiBody(0, col, vis, [wall.x, wall.y, wall.height / 2],
                                 physicsClientId=self.client)

    def step(self, state: DroneState) -> None:
        """Advance one physics step from `state`: rotor forces, then PyBullet integration."""
        self.drone.apply_forces(state)
        p.stepSimulation(physicsClientId=self.client)

    def visible_fraction(self, visible_pixels: int) -> float:
        """Share of the car's in-frame pixels that no wall hides (ground truth for the logs).

        Renders the segmentation once more with the walls moved out of sight; worlds without
        walls need no second render.
        """
        if not self.walls:
            return 1.0 if visible_pixels > 0 else 0.0
        for wall in self.walls:
            p.resetBasePositionAndOrientation(wall, [0, 0, -100], [0, 0, 0, 1], self.client)
        unoccluded = self.camera.render(self.drone.state(), segmentation_only=True)
        for wall, (pos, orn) in zip(self.walls, self.wall_poses, strict=True):
            p.resetBasePositionAndOrientation(wall, pos, orn, self.client)
        total = int(np.count_nonzero(unoccluded.seg == self.vehicle.uid))
        return visible_pixels / total if total else 0.0

    def close(self) -> None:
        if p.isConnected(self.client):
            p.disconnect(self.client)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
