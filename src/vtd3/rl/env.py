"""The vision-in-the-loop training environment of paper Section 4.2.1, as a gymnasium Env.

One step is one control period (0.3 s): the action in [-1, 1]^2 is scaled to the max speed as
the setpoint (vx, vy) (or, with td3.action increment, as its change, and with residual, as a
correction to the PD baseline's command for the same state: `control.td3.command_from_action`,
which the rollouts' controller calls too), `Flight.fly` holds it for the period, the camera
frame goes through the configured perception (oracle, yolo or yolo_raw, the same objects the
rollouts use) and the box becomes the observation (s1, s2) of Eqs. (7)-(8); what else the actor
sees (its last command, PD's command for the state, ...) `rl.training.Observed` adds from the
info, as `control.observation` lays it out. The reward is
Eqs. (9)-(12), the dense form or the privileged one (`rl/reward.py`). Its terms in the
metrics' units take what only the simulator knows, the drone's measured velocity and the car's
true position at the log rate over the step (`StepTrack`, from `Flight.fly`'s samples): they go
into the reward alone, never into the observation, so the actor sees the box whatever pays.
The info of every reset and step also holds `privileged`, the truth at its end as the critics
of td3.privileged_critic see it (`control.asymmetric.privileged_state`: the true offsets to the
car and its velocity relative to the drone); only training's critic wrapper reads it
(`rl.privileged`), so it never reaches the actor's observation either.

Episodes. The paper moves the car to a new random place in the drone's field of view every 100
steps. Here one placement is one episode: `reset` puts the drone back at its (jittered) start,
hovering, and puts the car at a random distance, lateral offset and heading in view;
after `relocate_steps` steps the episode is truncated (not terminated, so TD3 bootstraps
through it) and the next reset places the car anew. S_des is measured from 40 m behind the
placed car (rendered, or projected on the fast path), so s2 = 0 means "40 m away" whatever the
car's heading.

The car may drive. With `env.moving_fraction` above zero (the paper's car is parked) that share
of the episodes gives the car a random multi-leg path from its placement (`random_waypoints`:
random leg lengths and turns, a random stop at each corner), driven with the evaluation
trajectories' speed profile (`CarPath`: accelerate, cruise, decelerate, stop and turn), never
one of the evaluation trajectories itself. S_des stays the one of the placement, as a rollout's
stays the one of its start. Paths keep `GROUND_MARGIN` inside the ground.

Boxes. With `env.box: projected` no frame is rendered: the perception is the car's projected
shape with the detector's fitted box error (`perception/projected.py`), and S_des is projected
too, so a training step costs its physics alone.

No target. When perception reports no target the episode terminates: the observation is the
last state that was seen (the only one the drone has), the reward is `reward.lost_target`, a
penalty below the worst return of going on, and the next reset places the car anew. The info
then holds NaN for s1, s2 and the reward terms, which are undefined without a box.

The residual's base. With td3.action residual the env's PD sees each state once, as it is
observed (at a reset and after each step that sees the car), and its command for the state is
in the info as `base`: the command a zero output flies on the next step (None for the other
action modes). The info of a reset, as of a step, holds the state returned as s1 and s2 in
full precision; the observation is its float32.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import gymnasium as gym
import numpy as np

from vtd3.config import Config, Trajectory
from vtd3.control.asymmetric import privileged_state
from vtd3.control.observation import STATE_HIGH, STATE_LOW
from vtd3.control.td3 import command_from_action, residual_base
from vtd3.ground import GROUND_CENTRE, GROUND_HALF_SIZE
from vtd3.perception.base import Detection, PerceptionFactory
from vtd3.perception.state import StateReference
from vtd3.rl.reward import TERMS, StepTrack, TrackingReward
from vtd3.sim.flight import CarMotion, Flight, Sample
from vtd3.sim.trajectories import CarPath, CarPose, random_waypoints

ENV_ID = "vtd3/VisualTracking-v0"
MAX_PLACEMENT_TRIES = 20
GROUND_MARGIN = 10.0  # m between a moving car's path and the ground's edge


class VisualTrackingEnv(gym.Env[np.ndarray, np.ndarray]):
    """Follow a car from its camera image: observation (s1, s2), action (vx, vy) / Max."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, cfg: Config, perception: PerceptionFactory) -> None:
        self.cfg = cfg
        self.max_speed = cfg.sim.max_speed
        self.observation_space = gym.spaces.Box(STATE_LOW, STATE_HIGH, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.reward = TrackingReward(cfg.reward, self.max_speed, cfg.sim.desired_distance)
        self.flight = Flight(cfg)
        self.sensor = perception(self.flight)
        self.reference = StateReference(x_des=cfg.camera.width / 2, S_des=1.0)
        self.base = residual_base(cfg)
        self._state = np.zeros(2)
        self._base: np.ndarray | None = None
        self._command = np.zeros(2)
        self._velocity_before = np.zeros(2)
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

    def _motion(self, car: CarPose, rng: np.random.Generator) -> CarMotion:
        """The car's motion from its placement: parked, or with probability
        `moving_fraction` along a random multi-leg path (see the module doc)."""
        env = self.cfg.env
        # The paper's parked car draws nothing, so its placements stay as they were.
        if env.moving_fraction == 0.0 or rng.random() >= env.moving_fraction:
            return lambda t: car
        waypoints = random_waypoints(
            car, int(rng.integers(env.legs[0], env.legs[1] + 1)), env.leg_length,
            math.radians(env.max_turn_deg), _on_ground, rng)
        if len(waypoints) < 2:
            return lambda t: car
        vehicle = dataclasses.replace(self.cfg.vehicle, pause_s=rng.uniform(*env.pause_range))
        return CarPath(Trajectory("random", waypoints, ()), vehicle).pose

    def _observe(self) -> Detection | None:
        if not self.sensor.renders:
            return self.sensor.observe(None)
        return self.sensor.observe(self.flight.render(self.sensor.reads_segmentation))

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        rng = self.np_random
        for _ in range(MAX_PLACEMENT_TRIES):
            car = self._place_car(rng)
            motion = self._motion(car, rng)
            car = motion(0.0)  # a path may start in another heading than the placement's
            self.flight.reset(motion, rng)
            self.reference = StateReference(
                x_des=self.cfg.camera.width / 2,
                S_des=self.flight.reference_area(car, self.cfg.sim.desired_distance,
                                                 projected=not self.sensor.renders),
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
        self._command = np.zeros(2)  # the drone hovers at the start
        # The drone was at rest before its first step, as it is at the start.
        self._velocity_before = np.array(self.flight.state().velocity[:2])
        if self.base is not None:
            self.base.reset()
        self._base = self._base_for(self._state)
        self._steps = 0
        info = {"car": car, "s1": self._state[0], "s2": self._state[1], "base": self._base,
                "privileged": self._privileged(self.flight.sample())}
        return self._state.astype(np.float32), info

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        command = command_from_action(action, self._command, self.max_speed, self.cfg.td3,
                                      self._base)
        samples: list[Sample] = []
        self.flight.fly(float(command[0]), float(command[1]), samples.append)
        end = self.flight.sample()
        track = self._track(samples, end)
        detection = self._observe()
        self._steps += 1
        truncated = self._steps >= self.cfg.env.relocate_steps
        info: dict[str, Any] = {"command": command, "detected": detection is not None,
                                "base": self._base, "privileged": self._privileged(end)}
        prev_command, self._command = self._command, command
        if detection is None:
            info.update(s1=math.nan, s2=math.nan, **dict.fromkeys(TERMS, math.nan))
            return self._state.astype(np.float32), self.cfg.reward.lost_target, True, False, info
        state = np.array(self.reference.state(detection.box))
        terms = self.reward(self._state, prev_command, command, state, track)
        info.update(s1=state[0], s2=state[1], **{term: getattr(terms, term) for term in TERMS})
        self._state = state
        self._base = info["base"] = self._base_for(state)
        return state.astype(np.float32), terms.total, False, truncated, info

    def _base_for(self, state: np.ndarray) -> np.ndarray | None:
        """The residual base's command for the state just observed (None without one)."""
        return None if self.base is None else self.base.act(tuple(state))

    def _privileged(self, sample: Sample) -> np.ndarray:
        """The truth at `sample` as td3.privileged_critic's critics see it."""
        car, drone = sample.car, sample.drone
        gap = (car.x - drone.position[0], car.y - drone.position[1])
        relative = (car.speed * math.cos(car.yaw) - drone.velocity[0],
                    car.speed * math.sin(car.yaw) - drone.velocity[1])
        return privileged_state(gap, relative, self.cfg.sim.desired_distance, self.max_speed)

    def _track(self, samples: list[Sample], end: Sample) -> StepTrack:
        """The step's measurements at the log rate from the samples `fly` took (its start and
        every log period after) and the flight's `end`; keeps the velocity of the last sample,
        which is the one before the next step."""
        velocity = [self._velocity_before, *(s.drone.velocity[:2] for s in (*samples, end))]
        gap = [(s.car.x - s.drone.position[0], s.car.y - s.drone.position[1])
               for s in (*samples[1:], end)]
        self._velocity_before = np.array(samples[-1].drone.velocity[:2])
        return StepTrack(np.array(velocity), np.array(gap), self.cfg.sim.log_period_s)

    def close(self) -> None:
        self.flight.close()


def _on_ground(x: float, y: float) -> bool:
    """Whether (x, y) lies on the ground, at least GROUND_MARGIN inside its edge."""
    reach = GROUND_HALF_SIZE - GROUND_MARGIN
    return abs(x - GROUND_CENTRE[0]) <= reach and abs(y - GROUND_CENTRE[1]) <= reach


gym.register(id=ENV_ID, entry_point="vtd3.rl.env:VisualTrackingEnv")
