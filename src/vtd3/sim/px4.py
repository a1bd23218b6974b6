"""A PX4-style multicopter cascade: velocity setpoint in, four motor commands out.

    (vx, vy) setpoint, altitude hold
      -> PositionControl   velocity PID -> acceleration -> tilt-limited thrust  [mc_pos_control]
      -> AttitudeControl   quaternion P, reduced yaw weight -> body rates       [mc_att_control]
      -> RateControl       rate PID -> torque setpoint                          [mc_rate_control]
      -> ControlAllocator  pseudo-inverse mixer, desaturation -> motors         [control_allocator]

The structure, parameter names and defaults follow PX4 (v1.14); the algebra is written here in
ENU/FLU (z up) instead of PX4's NED/FRD. Torque setpoints are normalised as PX4's are (see
ControlAllocator), so PX4's rate gains keep their meaning on this airframe.
State estimation is ideal (ground truth), a departure from PX4's EKF2 listed in the report.
"""

from __future__ import annotations

import math

import numpy as np

from vtd3.config import PX4Params
from vtd3.sim.quadrotor import GRAVITY, DroneState, Quadrotor

# The 240 Hz loops (attitude, rate, allocation) compute on Python floats: numpy's overhead on
# 3- and 4-vectors was most of a training step's profile (np.cross alone a quarter of it).
# Quaternions are (w, x, y, z) tuples there.


def _quat_from_rotation(R: np.ndarray) -> np.ndarray:
    """Rotation matrix to unit quaternion (w, x, y, z), Shepperd's method."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q / np.linalg.norm(q)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors: np.cross's own products, without its axis handling."""
    a0, a1, a2 = np.asarray(a, dtype=float).tolist()
    b0, b1, b2 = np.asarray(b, dtype=float).tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _quat_mul(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float, float]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def _quat_conj(q: tuple[float, ...]) -> tuple[float, float, float, float]:
    return (q[0], -q[1], -q[2], -q[3])


def _body_z(q: tuple[float, ...]) -> tuple[float, float, float]:
    """Body z in the world: the third column of the rotation matrix of q."""
    w, x, y, z = q
    return (2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y))


def _quat_between(u: tuple[float, ...], v: tuple[float, ...]) -> tuple[float, float, float, float]:
    """Shortest rotation taking unit vector u to unit vector v."""
    u0, u1, u2 = u
    v0, v1, v2 = v
    w = 1.0 + (u0 * v0 + u1 * v1 + u2 * v2)
    axis = (u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0)
    if w < 1e-9:  # opposite vectors: rotate about any axis orthogonal to u
        axis = (0.0, u2, -u1)  # u x (1, 0, 0)
        if math.hypot(*axis) < 1e-6:
            axis = (-u2, 0.0, u0)  # u x (0, 1, 0)
        w = 0.0
    norm = math.sqrt(w * w + axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
    return (w / norm, axis[0] / norm, axis[1] / norm, axis[2] / norm)


def _lowpass_alpha(cutoff_hz: float, dt: float) -> float:
    """Smoothing factor of a first-order low-pass at `cutoff_hz`; 1 (no filter) for cutoff 0."""
    if cutoff_hz <= 0:
        return 1.0
    rc = 1.0 / (2 * math.pi * cutoff_hz)
    return dt / (rc + dt)


class PositionControl:
    """PX4 PositionControl in velocity mode with altitude hold (offboard velocity setpoints)."""

    def __init__(self, prm: PX4Params, dt: float) -> None:
        self.prm = prm
        self.dt = dt
        self.vel_p = np.array([prm.MPC_XY_VEL_P_ACC, prm.MPC_XY_VEL_P_ACC, prm.MPC_Z_VEL_P_ACC])
        self.vel_i = np.array([prm.MPC_XY_VEL_I_ACC, prm.MPC_XY_VEL_I_ACC, prm.MPC_Z_VEL_I_ACC])
        self.vel_d = np.array([prm.MPC_XY_VEL_D_ACC, prm.MPC_XY_VEL_D_ACC, prm.MPC_Z_VEL_D_ACC])
        self.tilt_max = math.radians(prm.MPC_TILTMAX_AIR)
        self._veld_alpha = _lowpass_alpha(prm.MPC_VELD_LP, dt)
        self.reset()

    def reset(self) -> None:
        self.vel_int = np.zeros(3)
        self.vel_dot = np.zeros(3)
        self._vel_prev: np.ndarray | None = None

    def update(self, state: DroneState, vel_sp_xy: np.ndarray) -> np.ndarray:
        """Return the thrust setpoint: a world vector in units of normalised collective thrust."""
        prm = self.prm
        vel = state.velocity
        if self._vel_prev is not None:
            raw = (vel - self._vel_prev) / self.dt
            self.vel_dot += self._veld_alpha * (raw - self.vel_dot)
        self._vel_prev = vel.copy()

        speed = float(np.hypot(*vel_sp_xy))
        if speed > prm.MPC_XY_VEL_MAX:
            vel_sp_xy = vel_sp_xy * (prm.MPC_XY_VEL_MAX / speed)
        vz_sp = prm.MPC_Z_P * (prm.altitude_sp - state.position[2])
        vz_sp = min(max(vz_sp, -prm.MPC_Z_VEL_MAX_DN), prm.MPC_Z_VEL_MAX_UP)
        vel_sp = np.array([vel_sp_xy[0], vel_sp_xy[1], vz_sp])

        vel_err = vel_sp - vel
        acc_sp = self.vel_p * vel_err + self.vel_int - self.vel_d * self.vel_dot

        # Acceleration -> thrust direction (tilt-limited) and collective: vertical first.
        body_z = np.array([acc_sp[0], acc_sp[1], GRAVITY])
        body_z /= np.linalg.norm(body_z)
        body_z = self._limit_tilt(body_z)
        thr_z = (acc_sp[2] + GRAVITY) * (prm.MPC_THR_HOVER / GRAVITY)
        collective = thr_z / body_z[2]
        collective = min(collective, prm.MPC_THR_MAX)
        thr_sp = body_z * collective

        # Saturate: vertical thrust in [THR_MIN, THR_MAX], horizontal from what is left, with at
        # least MPC_THR_XY_MARG kept for it (PX4 PositionControl::_velocityControl).
        thr_sp[2] = min(max(thr_sp[2], prm.MPC_THR_MIN), prm.MPC_THR_MAX)
        thr_z_max = math.sqrt(max(prm.MPC_THR_MAX**2 - prm.MPC_THR_XY_MARG**2, 0.0))
        thr_sp[2] = min(thr_sp[2], thr_z_max)
        thr_xy_max = math.sqrt(max(prm.MPC_THR_MAX**2 - thr_sp[2] ** 2, 0.0))
        thr_xy = float(np.hypot(thr_sp[0], thr_sp[1]))
        if thr_xy > thr_xy_max:
            thr_sp[:2] *= thr_xy_max / thr_xy

        # Anti-windup. xy: tracking anti-reset windup on the acceleration actually produced;
        # z: stop integrating while the vertical thrust is saturated in the error's direction.
        acc_xy_produced = thr_sp[:2] * (GRAVITY / prm.MPC_THR_HOVER)
        if float(acc_sp[:2] @ acc_sp[:2]) > float(acc_xy_produced @ acc_xy_produced):
            arw_gain = 2.0 / max(prm.MPC_XY_VEL_P_ACC, 1e-6)
            vel_err[:2] -= arw_gain * (acc_sp[:2] - acc_xy_produced)
        if (thr_sp[2] >= prm.MPC_THR_MAX and vel_err[2] > 0) or (
            thr_sp[2] <= prm.MPC_THR_MIN and vel_err[2] < 0
        ):
            vel_err[2] = 0.0
        self.vel_int += vel_err * self.vel_i * self.dt
        self.vel_int[2] = min(max(self.vel_int[2], -GRAVITY), GRAVITY)
        return thr_sp

    def _limit_tilt(self, body_z: np.ndarray) -> np.ndarray:
        tilt = math.acos(max(-1.0, min(1.0, body_z[2])))
        if tilt <= self.tilt_max:
            return body_z
        horiz = body_z[:2] / max(np.hypot(*body_z[:2]), 1e-12)
        s = math.sin(self.tilt_max)
        return np.array([horiz[0] * s, horiz[1] * s, math.cos(self.tilt_max)])


def attitude_from_thrust(thr_sp: np.ndarray, yaw_sp: float) -> tuple[np.ndarray, float]:
    """PX4 ControlMath::thrustToAttitude: attitude quaternion and collective thrust."""
    collective = float(np.linalg.norm(thr_sp))
    body_z = thr_sp / collective if collective > 1e-9 else np.array([0.0, 0.0, 1.0])
    x_c = np.array([math.cos(yaw_sp), math.sin(yaw_sp), 0.0])
    body_y = _cross(body_z, x_c)
    body_y /= np.linalg.norm(body_y)
    body_x = _cross(body_y, body_z)
    R_sp = np.column_stack([body_x, body_y, body_z])
    return _quat_from_rotation(R_sp), collective


class AttitudeControl:
    """PX4 AttitudeControl: tilt first, yaw with reduced weight, P gains to body rates."""

    def __init__(self, prm: PX4Params) -> None:
        self.gains = (prm.MC_ROLL_P, prm.MC_PITCH_P, prm.MC_YAW_P)
        self.yaw_w = prm.MC_YAW_WEIGHT
        self.rate_max = tuple(math.radians(r) for r in (
            prm.MC_ROLLRATE_MAX, prm.MC_PITCHRATE_MAX, prm.MC_YAWRATE_MAX))

    def update(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        q, qd = tuple(q.tolist()), tuple(qd.tolist())
        qd_red = _quat_mul(_quat_between(_body_z(q), _body_z(qd)), q)  # reduced attitude: tilt only
        q_mix = _quat_mul(_quat_conj(qd_red), qd)
        if q_mix[0] < 0:
            q_mix = tuple(-c for c in q_mix)
        w = min(max(q_mix[0], -1.0), 1.0)
        z = min(max(q_mix[3], -1.0), 1.0)
        q_mix = (math.cos(self.yaw_w * math.acos(w)), 0.0, 0.0,
                 math.sin(self.yaw_w * math.asin(z)))
        qe = _quat_mul(_quat_conj(q), _quat_mul(qd_red, q_mix))
        if qe[0] < 0:
            qe = tuple(-c for c in qe)
        rate_sp = [2.0 * e * g for e, g in zip(qe[1:], self.gains, strict=True)]
        # Restore the yaw gain that the yaw weight took away (PX4 does the same).
        if self.yaw_w > 1e-4:
            rate_sp[2] /= self.yaw_w
        return np.array([min(max(r, -m), m) for r, m in zip(rate_sp, self.rate_max, strict=True)])


class RateControl:
    """PX4 RateControl: PID on body rates with integrator limits, D on the filtered rate."""

    def __init__(self, prm: PX4Params, dt: float) -> None:
        self.dt = dt
        self.p = (prm.MC_ROLLRATE_P, prm.MC_PITCHRATE_P, prm.MC_YAWRATE_P)
        self.i = (prm.MC_ROLLRATE_I, prm.MC_PITCHRATE_I, prm.MC_YAWRATE_I)
        self.d = (prm.MC_ROLLRATE_D, prm.MC_PITCHRATE_D, prm.MC_YAWRATE_D)
        self.int_lim = (prm.MC_RR_INT_LIM, prm.MC_PR_INT_LIM, prm.MC_YR_INT_LIM)
        self._alpha = _lowpass_alpha(prm.MC_DTERM_CUTOFF, dt)
        self.reset()

    def reset(self) -> None:
        self.integral = [0.0, 0.0, 0.0]
        self._rate_f: list[float] | None = None
        self._rate_prev = [0.0, 0.0, 0.0]

    def update(self, rates: np.ndarray, rate_sp: np.ndarray) -> tuple[float, float, float]:
        rates, rate_sp = rates.tolist(), rate_sp.tolist()
        if self._rate_f is None:
            self._rate_f = list(rates)
            self._rate_prev = list(rates)
        a, dt, limit = self._alpha, self.dt, math.radians(400.0)
        torque = []
        for k in range(3):
            rate_f = self._rate_f[k] + a * (rates[k] - self._rate_f[k])
            ang_acc = (rate_f - self._rate_prev[k]) / dt
            self._rate_f[k] = self._rate_prev[k] = rate_f
            err = rate_sp[k] - rates[k]
            torque.append(self.p[k] * err + self.integral[k] - self.d[k] * ang_acc)
            # PX4 shrinks the integration of large errors (i_factor) to avoid wind-up in flips.
            i_factor = min(max(1.0 - (err / limit) ** 2, 0.0), 1.0)
            self.integral[k] = min(max(self.integral[k] + i_factor * self.i[k] * err * dt,
                                       -self.int_lim[k]), self.int_lim[k])
        return tuple(torque)


class ControlAllocator:
    """Pseudo-inverse allocation for quad-X, roll and pitch kept first, yaw reduced to fit.

    Torque setpoints are normalised as in PX4's ControlAllocationPseudoInverse: the roll and
    pitch columns of the inverse are scaled so that a unit setpoint moves the motors by
    1/sqrt(2) each, the yaw column so that its largest entry is 1. PX4's rate gains are tuned
    for exactly this scaling, which is why they fly this airframe unchanged.
    """

    def __init__(self, quad: Quadrotor) -> None:
        T = quad.max_thrust
        # Rows: roll, pitch and yaw torque (N m) and normalised collective per unit command.
        B = np.vstack([
            quad.rotor_xy[:, 1] * T,
            -quad.rotor_xy[:, 0] * T,
            -quad.rotor_ccw * quad.moment_ratio * T,
            np.full(4, 0.25),
        ])
        M = np.linalg.inv(B)
        n = 4  # rotors that produce roll (and pitch) torque
        rp_scale = max(math.sqrt(float(M[:, 0] @ M[:, 0]) / (n / 2)),
                       math.sqrt(float(M[:, 1] @ M[:, 1]) / (n / 2)))
        M[:, :2] /= rp_scale
        M[:, 2] /= float(M[:, 2].max())
        self.M = M
        # Its columns as floats, for the per-step arithmetic below.
        self._rp = tuple(zip(M[:, 0].tolist(), M[:, 1].tolist(), strict=True))
        self._yaw, self._thr = tuple(M[:, 2].tolist()), tuple(M[:, 3].tolist())

    def allocate(self, torque: tuple[float, float, float], collective: float) -> np.ndarray:
        roll, pitch, yaw = torque
        u_rp = [m0 * roll + m1 * pitch for m0, m1 in self._rp]
        u_thr = [m * collective for m in self._thr]
        u_yaw = [m * yaw for m in self._yaw]
        u = [a + b for a, b in zip(u_rp, u_thr, strict=True)]
        # Keep roll/pitch authority: shift the collective, then scale roll/pitch if still over.
        lo, hi = min(u), max(u)
        if hi - lo > 1.0:
            scale = 1.0 / (hi - lo)
            u = [a * scale + b for a, b in zip(u_rp, u_thr, strict=True)]
            lo, hi = min(u), max(u)
        if hi > 1.0:
            u = [a - (hi - 1.0) for a in u]
        elif lo < 0.0:
            u = [a - lo for a in u]
        # Add as much yaw as fits.
        k = 1.0
        for ui, yi in zip(u, u_yaw, strict=True):
            if yi > 0 and ui + yi > 1.0:
                k = min(k, (1.0 - ui) / yi)
            elif yi < 0 and ui + yi < 0.0:
                k = min(k, -ui / yi)
        k = max(k, 0.0)
        return np.array([min(max(a + k * y, 0.0), 1.0) for a, y in zip(u, u_yaw, strict=True)])


class PX4Controller:
    """The whole cascade, called once per physics step with the drone's true state."""

    def __init__(self, prm: PX4Params, quad: Quadrotor, physics_hz: int) -> None:
        decimation = physics_hz / prm.pos_rate_hz
        if abs(decimation - round(decimation)) > 1e-9:
            raise ValueError(
                f"px4.pos_rate_hz={prm.pos_rate_hz} does not divide the physics rate "
                f"{physics_hz} Hz"
            )
        self.prm = prm
        self._decimation = round(decimation)
        self.position = PositionControl(prm, 1.0 / prm.pos_rate_hz)
        self.attitude = AttitudeControl(prm)
        self.rate = RateControl(prm, 1.0 / physics_hz)
        self.allocator = ControlAllocator(quad)
        self.yaw_sp = math.radians(prm.yaw_sp_deg)
        self.velocity_sp = np.zeros(2)
        self.reset()

    def reset(self) -> None:
        self.position.reset()
        self.rate.reset()
        self._tick = 0
        self._q_sp = np.array([1.0, 0.0, 0.0, 0.0])
        self._collective = self.prm.MPC_THR_HOVER
        self.velocity_sp = np.zeros(2)

    def set_velocity(self, vx: float, vy: float) -> None:
        """Offboard velocity setpoint in the world frame (what the paper sends over MAVLink)."""
        self.velocity_sp = np.array([vx, vy], dtype=float)

    def update(self, state: DroneState) -> np.ndarray:
        if self._tick % self._decimation == 0:
            thr_sp = self.position.update(state, self.velocity_sp)
            self._q_sp, self._collective = attitude_from_thrust(thr_sp, self.yaw_sp)
        self._tick += 1
        rate_sp = self.attitude.update(state.quaternion, self._q_sp)
        torque = self.rate.update(state.rates, rate_sp)
        return self.allocator.allocate(torque, self._collective)

    @property
    def tilt_setpoint(self) -> float:
        return math.acos(max(-1.0, min(1.0, _body_z(tuple(self._q_sp.tolist()))[2])))
