"""The vision-in-the-loop training environment of paper Section 4.2.1, as a gymnasium Env.

One step is one control period (0.3 s): the action in [-1, 1]^2 is scaled to the max speed as
the setpoint (vx, vy) (or, with td3.action increment, as its change, and with residual, as a
correction to the PD baseline's command for the same state: `command_from_action`),
`Flight.fly` holds it for the period, the camera frame goes through the configured perception
(oracle, yolo or yolo_raw, the same objects the rollouts use) and the box becomes the observation
(s1, s2) of Eqs. (7)-(8). The reward is Eqs. (9)-(12) or the dense form (`control/reward.py`).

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
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import gymnasium as gym
import numpy as np

from vtd3.config import Config, TD3Params, Trajectory
from vtd3.control.pd import PDController
from vtd3.control.reward import TERMS, TrackingReward
from vtd3.control.state import StateReference
from vtd3.perception.base import Detection
from vtd3.rollout import PerceptionFactory
from vtd3.sim.flight import CarMotion, Flight
from vtd3.sim.trajectories import CarPath, CarPose, random_waypoints
from vtd3.sim.world import GROUND_CENTRE, GROUND_HALF_SIZE

ENV_ID = "vtd3/VisualTracking-v0"
MAX_PLACEMENT_TRIES = 20
GROUND_MARGIN = 10.0  # m between a moving car's path and the ground's edge


class VisualTrackingEnv(gym.Env[np.ndarray, np.ndarray]):
    """Follow a car from its camera image: observation (s1, s2), action (vx, vy) / Max."""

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
        self.base = residual_base(cfg)
        self._state = np.zeros(2)
        self._command = np.zeros(2)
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
        if self.base is not None:
            self.base.reset()
        self._steps = 0
        return self._state.astype(np.float32), {"car": car}

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        base = None if self.base is None else self.base.act(tuple(self._state))
        command = command_from_action(action, self._command, self.max_speed, self.cfg.td3, base)
        self.flight.fly(float(command[0]), float(command[1]))
        detection = self._observe()
        self._steps += 1
        truncated = self._steps >= self.cfg.env.relocate_steps
        info: dict[str, Any] = {"command": command, "detected": detection is not None}
        prev_command, self._command = self._command, command
        if detection is None:
            info.update(s1=math.nan, s2=math.nan, **dict.fromkeys(TERMS, math.nan))
            return self._state.astype(np.float32), self.cfg.reward.lost_target, True, False, info
        state = np.array(self.reference.state(detection.box))
        terms = self.reward(self._state, prev_command, command, state)
        info.update(s1=state[0], s2=state[1], **{term: getattr(terms, term) for term in TERMS})
        self._state = state
        return state.astype(np.float32), terms.total, False, truncated, info

    def close(self) -> None:
        self.flight.close()


def residual_base(cfg: Config) -> PDController | None:
    """The PD baseline whose command a td3.action residual corrects (the pd section's gains,
    its derivative over the control period), or None for the other action modes. Training env
    and rollout controller each own one and feed it the states their actor sees, so the base
    is PD's rollout command for those states."""
    if cfg.td3.action != "residual":
        return None
    return PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)


def _base_command(base: np.ndarray | None) -> np.ndarray:
    if base is None:
        raise ValueError("td3.action residual corrects the PD baseline's command: pass it as "
                         "`base` (residual_base)")
    return np.asarray(base, dtype=float)


def command_from_action(action: np.ndarray, previous: np.ndarray, max_speed: float,
                        params: TD3Params, base: np.ndarray | None = None) -> np.ndarray:
    """The velocity setpoint (vx, vy) in m/s that the actor's output in [-1, 1]^2 asks for:
    the output times Max (td3.action absolute, the paper's), the previous command changed by
    the output times max_increment Max (increment, the velocity form), or PD's command for this
    state, `base`, corrected by the output times max_residual Max (residual); the last two kept
    within +-Max."""
    u = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
    if params.action == "increment":
        step = u * params.max_increment * max_speed
        return np.clip(np.asarray(previous, dtype=float) + step, -max_speed, max_speed)
    if params.action == "residual":
        correction = u * params.max_residual * max_speed
        return np.clip(_base_command(base) + correction, -max_speed, max_speed)
    return u * max_speed


def action_for_command(command: np.ndarray, previous: np.ndarray, max_speed: float,
                       params: TD3Params, base: np.ndarray | None = None) -> np.ndarray:
    """The actor's output in [-1, 1]^2 that flies `command` (m/s) after `previous` (and, for
    residual, over PD's `base`): the inverse of `command_from_action`, clipped to what one
    action can ask for."""
    command = np.asarray(command, dtype=float)
    if params.action == "increment":
        u = (command - np.asarray(previous, dtype=float)) / (params.max_increment * max_speed)
    elif params.action == "residual":
        u = (command - _base_command(base)) / (params.max_residual * max_speed)
    else:
        u = command / max_speed
    return np.clip(u, -1.0, 1.0)


def _on_ground(x: float, y: float) -> bool:
    """Whether (x, y) lies on the ground, at least GROUND_MARGIN inside its edge."""
    reach = GROUND_HALF_SIZE - GROUND_MARGIN
    return abs(x - GROUND_CENTRE[0]) <= reach and abs(y - GROUND_CENTRE[1]) <= reach


gym.register(id=ENV_ID, entry_point="vtd3.env:VisualTrackingEnv")
