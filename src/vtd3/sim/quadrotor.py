"""An F450 quadrotor as a rigid body in PyBullet, flown by four rotors.

Frames: world ENU (z up); body FLU (x forward, y left, z up). Rotors follow PX4's quad-X
numbering: 1 front-right (CCW), 2 rear-left (CCW), 3 front-left (CW), 4 rear-right (CW).
Each rotor's speed follows its command through a first-order lag (the motor and ESC); its thrust
is k_f w^2 along body z and its drag torque k_m w^2 about body z, opposite to its spin. Linear
aerodynamic drag acts on the world velocity. PyBullet integrates the rigid body.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pybullet as p

from vtd3.config import DroneParams

# (x, y) unit directions of rotors 1..4 in FLU, and +1 for CCW spin seen from above.
_ROTOR_DIRS = ((1, -1), (-1, 1), (1, 1), (-1, -1))
_ROTOR_CCW = (1, 1, -1, -1)
GRAVITY = 9.81


class DroneState(NamedTuple):
    """The drone's true state, in Python floats: the PX4 cascade reads it 72 times a control
    step, where numpy's per-call overhead on 3-vectors cost more than the arithmetic
    (np.asarray(state.position) where a vector is wanted)."""

    position: tuple[float, float, float]  # world, m
    velocity: tuple[float, float, float]  # world, m/s
    quaternion: tuple[float, float, float, float]  # body-to-world, (w, x, y, z)
    rotation: tuple[tuple[float, float, float], ...]  # body-to-world 3x3, by rows
    rates: tuple[float, float, float]  # body angular velocity, rad/s

    @property
    def euler(self) -> tuple[float, float, float]:
        """Roll, pitch, yaw (rad), ZYX convention."""
        (r00, _, _), (r10, _, _), (r20, r21, r22) = self.rotation
        roll = math.atan2(r21, r22)
        pitch = -math.asin(max(-1.0, min(1.0, r20)))
        yaw = math.atan2(r10, r00)
        return roll, pitch, yaw

    @property
    def tilt(self) -> float:
        """Angle between body z and world z (rad)."""
        return math.acos(max(-1.0, min(1.0, self.rotation[2][2])))


class Quadrotor:
    """Rigid body, rotor and motor model of the F450."""

    def __init__(self, client: int, params: DroneParams, dt: float) -> None:
        self.client = client
        self.params = params
        self.dt = dt
        arm = params.arm_length / math.sqrt(2)
        self.rotor_xy = np.array([(dx * arm, dy * arm) for dx, dy in _ROTOR_DIRS])
        self.rotor_ccw = np.array(_ROTOR_CCW, dtype=float)
        self.max_thrust = params.rotor_thrust_coef * params.rotor_max_speed**2  # per rotor, N
        self.moment_ratio = params.rotor_moment_coef / params.rotor_thrust_coef  # Q/T, m
        self._lag = 1.0 - math.exp(-dt / params.motor_time_constant)
        self._drag = (params.drag_coef_xy, params.drag_coef_xy, params.drag_coef_z)
        self._rotor_xy = tuple(tuple(xy) for xy in self.rotor_xy.tolist())
        self._speeds = [0.0] * 4  # rotor speeds and their commands, rad/s
        self._speed_cmd = [0.0] * 4

        half = [params.arm_length * 0.75, params.arm_length * 0.75, 0.05]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
        arm_vis = p.createVisualShape(
            p.GEOM_BOX, halfExtents=[params.arm_length, 0.015, 0.015],
            rgbaColor=[0.9, 0.9, 0.9, 1], physicsClientId=client,
        )
        self.uid = p.createMultiBody(
            params.mass, col, arm_vis, [0, 0, 1], p.getQuaternionFromEuler([0, 0, math.pi / 4]),
            physicsClientId=client,
        )
        # The collision box's own inertia is replaced by the measured F450 inertia; PyBullet's
        # default damping would add drag we model ourselves.
        p.changeDynamics(self.uid, -1, mass=params.mass, localInertiaDiagonal=list(params.inertia),
                         linearDamping=0.0, angularDamping=0.0, physicsClientId=client)

    @property
    def thrust_to_weight(self) -> float:
        return 4 * self.max_thrust / (self.params.mass * GRAVITY)

    def reset(self, position: np.ndarray, yaw: float) -> None:
        """Place the drone at rest, motors spinning at hover speed."""
        p.resetBasePositionAndOrientation(
            self.uid, list(position), p.getQuaternionFromEuler([0, 0, yaw]), self.client
        )
        p.resetBaseVelocity(self.uid, [0, 0, 0], [0, 0, 0], self.client)
        hover = math.sqrt(self.params.mass * GRAVITY / (4 * self.params.rotor_thrust_coef))
        self._speeds = [hover] * 4
        self._speed_cmd = [hover] * 4

    def state(self) -> DroneState:
        pos, orn = p.getBasePositionAndOrientation(self.uid, self.client)
        vel, (wx, wy, wz) = p.getBaseVelocity(self.uid, self.client)
        r = p.getMatrixFromQuaternion(orn)  # row-major
        rates = (r[0] * wx + r[3] * wy + r[6] * wz,  # R^T omega: the world rate in the body
                 r[1] * wx + r[4] * wy + r[7] * wz,
                 r[2] * wx + r[5] * wy + r[8] * wz)
        return DroneState(pos, vel, (orn[3], orn[0], orn[1], orn[2]), (r[0:3], r[3:6], r[6:9]),
                          rates)

    def command(self, u: Sequence[float]) -> None:
        """Set the four normalised motor commands in [0, 1]; the ESC maps them linearly to
        thrust (w_cmd = w_max sqrt(u)), as PX4 assumes with THR_MDL_FAC = 0."""
        w_max = self.params.rotor_max_speed
        self._speed_cmd = [w_max * math.sqrt(min(max(c, 0.0), 1.0)) for c in u]

    def apply_forces(self, state: DroneState) -> None:
        """Advance the motor lag by one step and apply rotor and drag forces for the next one.

        `state` is the state just read for the controller, so PyBullet is queried once a step.
        Python floats, not numpy: this runs at the physics rate on 4-vectors.
        """
        lag, k_f, k_m = self._lag, self.params.rotor_thrust_coef, self.params.rotor_moment_coef
        self._speeds = [w + lag * (c - w) for w, c in zip(self._speeds, self._speed_cmd,
                                                         strict=True)]
        w2 = [w * w for w in self._speeds]
        thrust = [k_f * x for x in w2]
        torque_body = (
            sum(y * t for (_, y), t in zip(self._rotor_xy, thrust, strict=True)),
            sum(-x * t for (x, _), t in zip(self._rotor_xy, thrust, strict=True)),
            # A CCW rotor drags the airframe clockwise (negative z).
            sum(-ccw * (k_m * x) for ccw, x in zip(_ROTOR_CCW, w2, strict=True)),
        )
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = state.rotation
        total = sum(thrust)
        vx, vy, vz = state.velocity
        dx, dy, dz = self._drag
        force = [r02 * total - dx * vx, r12 * total - dy * vy, r22 * total - dz * vz]
        tx, ty, tz = torque_body
        torque = [r00 * tx + r01 * ty + r02 * tz, r10 * tx + r11 * ty + r12 * tz,
                  r20 * tx + r21 * ty + r22 * tz]
        # World-frame force at the centre of mass and world-frame torque: PyBullet's LINK_FRAME
        # torque flag is unreliable, so the rotation is done here.
        p.applyExternalForce(self.uid, -1, force, state.position, p.WORLD_FRAME,
                             self.client)
        p.applyExternalTorque(self.uid, -1, torque, p.WORLD_FRAME, self.client)
