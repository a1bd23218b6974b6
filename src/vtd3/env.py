"""The vision-in-the-loop training environment of paper Section 4.2.1, as a gymnasium Env.

One step is one control period (0.3 s): the action in [-1, 1]^2 is scaled to the max speed as
the setpoint (vx, vy), `Flight.fly` holds it for the period, the camera frame goes through the
configured perception (oracle or yolo, the same objects the rollouts use) and the box becomes
the observation (s1, s2) of Eqs. (7)-(8). The reward is Eqs. (9)-(12) (`control/reward.py`).

Episodes. The paper moves the car to a new random place in the drone's field of view every 100
steps. Here one placement is one episode: `reset` puts the drone back at its (jittered) start,
hovering, and puts the car at a random distance, lateral offset and heading in view;
after `relocate_steps` steps the episode is truncated (not terminated, so TD3 bootstraps
through it) and the next reset places the car anew. S_des is measured by rendering the placed
car from 40 m behind it, so s2 = 0 means "40 m away" whatever the car's heading.

The car may drive. With `env.drive_range` above zero (the paper's car is parked) it drives a
random length straight along its heading, as one segment of the evaluation trajectories
(accelerate, cruise, decelerate in `vehicle.segment_s`), and then stands still. Its heading does
not change, so S_des stays the reference of the whole episode. The drive stops short of the
ground's edge.

No target. When perception reports no target the episode terminates: the observation is the
last state that was seen (the only one the drone has), the reward is `reward.lost_target`, a
penalty below the worst return of going on, and the next reset places the car anew. The info
then holds NaN for s1, s2 and the three terms, which are undefined without a box.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from vtd3.config import Config, Trajectory
from vtd3.control.reward import TrackingReward
from vtd3.control.state import StateReference
from vtd3.perception.base import Detection
from vtd3.rollout import PerceptionFactory
from vtd3.sim.flight import CarMotion, Flight
from vtd3.sim.trajectories import CarPath, CarPose
from vtd3.sim.world import GROUND_CENTRE, GROUND_HALF_SIZE

ENV_ID = "vtd3/VisualTracking-v0"
MAX_PLACEMENT_TRIES = 20
GROUND_MARGIN = 10.0  # m between the end of a drive and the ground's edge


class VisualTrackingEnv(gym.Env[np.ndarray, np.ndarray]):
    """Follow a parked car from its camera image: observation (s1, s2), action (vx, vy) / Max."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, cfg: Config, perception: PerceptionFactory) -> None:
        self.cfg = cfg
        self.max_speed = cfg.sim.max_speed
        # s1 is the box centre's offset in half image widths, so it lies in [-1, 1]; s2 >= -1
        # because a seen box has a positive area, and it has no upper bound (a close car).
        self.observation_space = gym.spaces.Box(
            low=np.array([-1.0, -1.0], np.float32), high=np.array([1.0, np.inf], np.float32),
            dtype=np.float32,
        )
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.reward = TrackingReward(cfg.reward, self.max_speed)
        self.flight = Flight(cfg)
        self.sensor = perception(self.flight)
        self.reference = StateReference(x_des=cfg.camera.width / 2, S_des=1.0)
        self._state = np.zeros(2)
        self._steps = 0

    def _place_car(self, rng: np.random.Generator) -> CarPose:
        """A parked car at a random distance ahead of the drone's ideal start, a random lateral
        offset inside `lateral_fraction` of the half field of view there, facing anywhere."""
        near, far = self.cfg.env.distance_range
        distance = rng.uniform(near, far)
        half_width = distance * math.tan(math.radians(self.cfg.camera.hfov_deg) / 2)
        lateral = rng.uniform(-1.0, 1.0) * self.cfg.env.lateral_fraction * half_width
        x0, y0, _ = self.cfg.drone.start
        return CarPose(x0 + lateral, y0 + distance, rng.uniform(-math.pi, math.pi), 0.0)

    def _drive(self, car: CarPose, rng: np.random.Generator) -> CarMotion:
        """The car's motion from its placement: straight ahead along its heading for a random
        length in `env.drive_range`, shortened to stay on the ground, then parked."""
        low, high = self.cfg.env.drive_range
        # The paper's parked car (high == 0) draws nothing, so its placements stay as they were.
        length = min(rng.uniform(low, high), _room_ahead(car)) if high > 0.0 else 0.0
        if length <= 0.0:
            return lambda t: car
        end = (car.x + length * math.cos(car.yaw), car.y + length * math.sin(car.yaw))
        return CarPath(Trajectory("drive", ((car.x, car.y), end), ()), self.cfg.vehicle).pose

    def _observe(self) -> Detection | None:
        return self.sensor.observe(self.flight.render())

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        rng = self.np_random
        for _ in range(MAX_PLACEMENT_TRIES):
            car = self._place_car(rng)
            self.flight.reset(self._drive(car, rng), rng)
            self.reference = StateReference(
                x_des=self.cfg.camera.width / 2,
                S_des=self.flight.reference_area(car, self.cfg.sim.desired_distance),
            )
            self.sensor.reset()
            detection = self._observe()
            if detection is not None:
                break
        else:
            raise RuntimeError(
                f"perception saw no car in {MAX_PLACEMENT_TRIES} placements in view "
                f"(env.distance_range={self.cfg.env.distance_range}, "
                f"env.lateral_fraction={self.cfg.env.lateral_fraction})"
            )
        self._state = np.array(self.reference.state(detection.box))
        self._steps = 0
        return self._state.astype(np.float32), {"car": car}

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        command = np.clip(np.asarray(action, dtype=float), -1.0, 1.0) * self.max_speed
        self.flight.fly(float(command[0]), float(command[1]))
        detection = self._observe()
        self._steps += 1
        truncated = self._steps >= self.cfg.env.relocate_steps
        info: dict[str, Any] = {"command": command, "detected": detection is not None}
        if detection is None:
            nan = math.nan
            info.update(s1=nan, s2=nan, Rs=nan, Rspeed=nan, Rstability=nan)
            return self._state.astype(np.float32), self.cfg.reward.lost_target, True, False, info
        state = np.array(self.reference.state(detection.box))
        terms = self.reward(self._state, command, state)
        info.update(s1=state[0], s2=state[1], Rs=terms.Rs, Rspeed=terms.Rspeed,
                    Rstability=terms.Rstability)
        self._state = state
        return state.astype(np.float32), terms.total, False, truncated, info

    def close(self) -> None:
        self.flight.close()


def _room_ahead(car: CarPose) -> float:
    """How far the car can drive along its heading before it comes within GROUND_MARGIN of the
    ground's edge (0 if it is already there)."""
    room = math.inf
    for position, step, centre in ((car.x, math.cos(car.yaw), GROUND_CENTRE[0]),
                                   (car.y, math.sin(car.yaw), GROUND_CENTRE[1])):
        limit = centre + math.copysign(GROUND_HALF_SIZE - GROUND_MARGIN, step)
        if abs(step) > 1e-9:
            room = min(room, (limit - position) / step)
    return max(room, 0.0)


gym.register(id=ENV_ID, entry_point="vtd3.env:VisualTrackingEnv")
