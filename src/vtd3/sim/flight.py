"""One drone, its PX4 cascade and the car in a world: the plant that tracking controllers fly.

`Flight` hides the physics rate from the layers above: a controller gives a velocity setpoint,
`fly` holds it for one control period (72 physics steps at 240 Hz and 0.3 s) and reports samples
at the log rate; `render` returns what the camera sees now. The car's pose is a function of
time, so the closed-loop rollout and the training environment differ only in that function.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p

from vtd3.config import Config, Wall
from vtd3.sim.camera import Frame, mask_box
from vtd3.sim.px4 import PX4Controller
from vtd3.sim.quadrotor import DroneState
from vtd3.sim.trajectories import CarPose
from vtd3.sim.vehicle import car_points, car_to_world
from vtd3.sim.world import World

CarMotion = Callable[[float], CarPose]


@dataclass(frozen=True)
class Sample:
    t: float
    car: CarPose
    drone: DroneState


def level_state(position: Sequence[float], yaw: float) -> DroneState:
    """A drone at rest and level at `position`: used to render reference views."""
    c, s = math.cos(yaw), math.sin(yaw)
    x, y, z = (float(v) for v in position)
    return DroneState(position=(x, y, z), velocity=(0.0, 0.0, 0.0),
                      quaternion=(math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)),
                      rotation=((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)),
                      rates=(0.0, 0.0, 0.0))


class Flight:
    def __init__(self, cfg: Config, walls: tuple[Wall, ...] = ()) -> None:
        self.cfg = cfg
        self.world = World(cfg.drone, cfg.vehicle, cfg.camera, walls, cfg.sim.physics_hz)
        self.px4 = PX4Controller(cfg.px4, self.world.drone, cfg.sim.physics_hz)
        self.yaw = math.radians(cfg.px4.yaw_sp_deg)
        self.steps_per_control = cfg.physics_steps_per_control
        self.steps_per_log = cfg.physics_steps_per_log
        self.car_motion: CarMotion = lambda t: CarPose(*cfg.drone.start[:2], 0.0, 0.0)
        self.time = 0.0

    def reset(self, car_motion: CarMotion, rng: np.random.Generator | None = None,
              start: np.ndarray | None = None) -> None:
        """Start a new episode: drone hovering at `start` (default: the configured start,
        jittered by up to `start_jitter` of each coordinate with `rng`), car at its t = 0 pose."""
        d = self.cfg.drone
        pos = np.array(d.start if start is None else start, dtype=float)
        if rng is not None:
            pos = pos * (1.0 + rng.uniform(-d.start_jitter, d.start_jitter, size=3))
        self.world.drone.reset(pos, self.yaw)
        self.px4.reset()
        self.car_motion = car_motion
        self.time = 0.0
        self.world.vehicle.place(car_motion(0.0))

    @property
    def uid(self) -> int:
        return self.world.vehicle.uid

    def state(self) -> DroneState:
        return self.world.drone.state()

    def render(self, segmentation: bool = True) -> Frame:
        """The camera frame now; without its segmentation mask where nothing reads it."""
        self.world.vehicle.place(self.car_motion(self.time))
        return self.world.camera.render(self.world.drone.state(), segmentation=segmentation)

    def reference_area(self, car: CarPose, distance: float, projected: bool = False) -> float:
        """S_des: area (px^2) of the car's box seen from the ideal start, `distance` behind it
        along -y at the configured altitude, level. Measured by rendering, never typed; with
        `projected`, by projecting the car's shape as the training fast path sees every box.

        The drone's own body (at its jittered start, which may be right in front of the ideal
        eye) is moved out of sight for this render and put back exactly as it was.
        """
        eye = np.array([car.x, car.y - distance, self.cfg.px4.altitude_sp])
        if projected:
            points = car_to_world(car_points(self.cfg.vehicle), car)
            box = self.world.camera.project(points, level_state(eye, self.yaw))
            if box is None:
                raise RuntimeError(f"the car at {car} is not in view from {eye.tolist()}")
            return box.area
        uid, client = self.world.drone.uid, self.world.client
        pose = p.getBasePositionAndOrientation(uid, client)
        velocity = p.getBaseVelocity(uid, client)
        p.resetBasePositionAndOrientation(uid, [0.0, 0.0, -50.0], pose[1], client)
        self.world.vehicle.place(car)
        frame = self.world.camera.render(level_state(eye, self.yaw), segmentation_only=True)
        p.resetBasePositionAndOrientation(uid, *pose, client)
        p.resetBaseVelocity(uid, *velocity, client)
        self.world.vehicle.place(self.car_motion(self.time))
        box, _ = mask_box(frame.seg, self.uid)
        if box is None:
            raise RuntimeError(f"the car at {car} is not in view from {eye.tolist()}")
        return box.area

    def sample(self) -> Sample:
        """The car and the drone now, as `fly` samples them: after `fly`, the period's end."""
        return Sample(self.time, self.car_motion(self.time), self.state())

    def fly(self, vx: float, vy: float, on_sample: Callable[[Sample], None] | None = None) -> None:
        """Hold the velocity setpoint for one control period, sampling at the log rate."""
        self.px4.set_velocity(vx, vy)
        world, drone, px4 = self.world, self.world.drone, self.px4
        for k in range(self.steps_per_control):
            state = drone.state()
            if on_sample is not None and k % self.steps_per_log == 0:
                on_sample(Sample(self.time, self.car_motion(self.time), state))
            drone.command(px4.update(state))
            world.step(state)
            self.time += world.dt

    def close(self) -> None:
        self.world.close()
