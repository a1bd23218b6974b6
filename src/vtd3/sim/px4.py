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

# The cascade computes on Python floats, quaternions as (w, x, y, z) tuples: it runs 72 times a
# control step, and numpy's per-call overhead on 3- and 4-vectors was most of a training step's
# profile (np.cross alone a quarter of it). numpy builds only the allocation matrix, once.

Vec3 = tuple[float, float, float]


def _quat_from_rotation(R: tuple[tuple[float, ...], ...]) -> tuple[float, float, float, float]:
    """Rotation matrix (rows) to unit quaternion (w, x, y, z), Shepperd's method."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    tr = r00 + r11 + r22
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = (0.25 * s, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s)
    elif r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        q = ((r21 - r12) / s, 0.25 * s, (r01 + r10) / s, (r02 + r20) / s)
    elif r11 > r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        q = ((r02 - r20) / s, (r01 + r10) / s, 0.25 * s, (r12 + r21) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
        q = ((r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, 0.25 * s)
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)


def _cross(a: tuple[float, ...], b: tuple[float, ...]) -> Vec3:
    a0, a1, a2 = a
    b0, b1, b2 = b
    return (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)


def _unit(v: tuple[float, ...]) -> Vec3:
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n)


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
        self.vel_p = (prm.MPC_XY_VEL_P_ACC, prm.MPC_XY_VEL_P_ACC, prm.MPC_Z_VEL_P_ACC)
        self.vel_i = (prm.MPC_XY_VEL_I_ACC, prm.MPC_XY_VEL_I_ACC, prm.MPC_Z_VEL_I_ACC)
        self.vel_d = (prm.MPC_XY_VEL_D_ACC, prm.MPC_XY_VEL_D_ACC, prm.MPC_Z_VEL_D_ACC)
        self.tilt_max = math.radians(prm.MPC_TILTMAX_AIR)
        self._veld_alpha = _lowpass_alpha(prm.MPC_VELD_LP, dt)
        # The vertical thrust's ceiling: MPC_THR_XY_MARG kept for the horizontal.
        self._thr_z_max = math.sqrt(max(prm.MPC_THR_MAX**2 - prm.MPC_THR_XY_MARG**2, 0.0))
        self.reset()

    def reset(self) -> None:
        self.vel_int = [0.0, 0.0, 0.0]
        self.vel_dot = [0.0, 0.0, 0.0]
        self._vel_prev: Vec3 | None = None

    def update(self, state: DroneState, vel_sp_xy: tuple[float, float]) -> Vec3:
        """Return the thrust setpoint: a world vector in units of normalised collective thrust."""
        prm, dt = self.prm, self.dt
        vel = state.velocity
        if self._vel_prev is not None:
            a = self._veld_alpha
            self.vel_dot = [d + a * ((v - v0) / dt - d)
                            for d, v, v0 in zip(self.vel_dot, vel, self._vel_prev, strict=True)]
        self._vel_prev = vel

        vx_sp, vy_sp = vel_sp_xy
        speed = math.hypot(vx_sp, vy_sp)
        if speed > prm.MPC_XY_VEL_MAX:
            vx_sp, vy_sp = (vx_sp * (prm.MPC_XY_VEL_MAX / speed),
                            vy_sp * (prm.MPC_XY_VEL_MAX / speed))
        vz_sp = prm.MPC_Z_P * (prm.altitude_sp - state.position[2])
        vz_sp = min(max(vz_sp, -prm.MPC_Z_VEL_MAX_DN), prm.MPC_Z_VEL_MAX_UP)

        vel_err = [vx_sp - vel[0], vy_sp - vel[1], vz_sp - vel[2]]
        ax, ay, az = (p * e + i - d * dd for p, e, i, d, dd in zip(
            self.vel_p, vel_err, self.vel_int, self.vel_d, self.vel_dot, strict=True))

        # Acceleration -> thrust direction (tilt-limited) and collective: vertical first.
        body_z = self._limit_tilt(_unit((ax, ay, GRAVITY)))
        thr_z = (az + GRAVITY) * (prm.MPC_THR_HOVER / GRAVITY)
        collective = min(thr_z / body_z[2], prm.MPC_THR_MAX)
        tx, ty, tz = (c * collective for c in body_z)

        # Saturate: vertical thrust in [THR_MIN, THR_MAX], horizontal from what is left, with at
        # least MPC_THR_XY_MARG kept for it (PX4 PositionControl::_velocityControl).
        tz = min(min(max(tz, prm.MPC_THR_MIN), prm.MPC_THR_MAX), self._thr_z_max)
        thr_xy_max = math.sqrt(max(prm.MPC_THR_MAX**2 - tz**2, 0.0))
        thr_xy = math.hypot(tx, ty)
        if thr_xy > thr_xy_max:
            tx, ty = tx * (thr_xy_max / thr_xy), ty * (thr_xy_max / thr_xy)

        # Anti-windup. xy: tracking anti-reset windup on the acceleration actually produced;
        # z: stop integrating while the vertical thrust is saturated in the error's direction.
        px, py = tx * (GRAVITY / prm.MPC_THR_HOVER), ty * (GRAVITY / prm.MPC_THR_HOVER)
        if ax * ax + ay * ay > px * px + py * py:
            arw_gain = 2.0 / max(prm.MPC_XY_VEL_P_ACC, 1e-6)
            vel_err[0] -= arw_gain * (ax - px)
            vel_err[1] -= arw_gain * (ay - py)
        if (tz >= prm.MPC_THR_MAX and vel_err[2] > 0) or (tz <= prm.MPC_THR_MIN and vel_err[2] < 0):
            vel_err[2] = 0.0
        self.vel_int = [i + e * ki * dt
                        for i, e, ki in zip(self.vel_int, vel_err, self.vel_i, strict=True)]
        self.vel_int[2] = min(max(self.vel_int[2], -GRAVITY), GRAVITY)
        return (tx, ty, tz)

    def _limit_tilt(self, body_z: Vec3) -> Vec3:
        tilt = math.acos(max(-1.0, min(1.0, body_z[2])))
        if tilt <= self.tilt_max:
            return body_z
        horiz = max(math.hypot(body_z[0], body_z[1]), 1e-12)
        s = math.sin(self.tilt_max)
        return (body_z[0] / horiz * s, body_z[1] / horiz * s, math.cos(self.tilt_max))


def attitude_from_thrust(thr_sp: Vec3, yaw_sp: float) -> tuple[tuple[float, ...], float]:
    """PX4 ControlMath::thrustToAttitude: attitude quaternion and collective thrust."""
    collective = math.sqrt(thr_sp[0] ** 2 + thr_sp[1] ** 2 + thr_sp[2] ** 2)
    body_z = (tuple(t / collective for t in thr_sp) if collective > 1e-9
              else (0.0, 0.0, 1.0))
    x_c = (math.cos(yaw_sp), math.sin(yaw_sp), 0.0)
    body_y = _unit(_cross(body_z, x_c))
    body_x = _cross(body_y, body_z)
    R_sp = tuple(zip(body_x, body_y, body_z, strict=True))  # the three as columns
    return _quat_from_rotation(R_sp), collective


class AttitudeControl:
    """PX4 AttitudeControl: tilt first, yaw with reduced weight, P gains to body rates."""

    def __init__(self, prm: PX4Params) -> None:
        self.gains = (prm.MC_ROLL_P, prm.MC_PITCH_P, prm.MC_YAW_P)
        self.yaw_w = prm.MC_YAW_WEIGHT
        self.rate_max = tuple(math.radians(r) for r in (
            prm.MC_ROLLRATE_MAX, prm.MC_PITCHRATE_MAX, prm.MC_YAWRATE_MAX))

    def update(self, q: tuple[float, ...], qd: tuple[float, ...]) -> Vec3:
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
        return tuple(min(max(r, -m), m) for r, m in zip(rate_sp, self.rate_max, strict=True))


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

    def update(self, rates: Vec3, rate_sp: Vec3) -> Vec3:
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

    def allocate(self, torque: Vec3, collective: float) -> list[float]:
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
        return [min(max(a + k * y, 0.0), 1.0) for a, y in zip(u, u_yaw, strict=True)]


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
        self.velocity_sp = (0.0, 0.0)
        self.reset()

    def reset(self) -> None:
        self.position.reset()
        self.rate.reset()
        self._tick = 0
        self._q_sp: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0)
        self._collective = self.prm.MPC_THR_HOVER
        self.velocity_sp = (0.0, 0.0)

    def set_velocity(self, vx: float, vy: float) -> None:
        """Offboard velocity setpoint in the world frame (what the paper sends over MAVLink)."""
        self.velocity_sp = (float(vx), float(vy))

    def update(self, state: DroneState) -> list[float]:
        """The four motor commands in [0, 1] for this physics step."""
        if self._tick % self._decimation == 0:
            thr_sp = self.position.update(state, self.velocity_sp)
            self._q_sp, self._collective = attitude_from_thrust(thr_sp, self.yaw_sp)
        self._tick += 1
        rate_sp = self.attitude.update(state.quaternion, self._q_sp)
        torque = self.rate.update(state.rates, rate_sp)
        return self.allocator.allocate(torque, self._collective)

    @property
    def tilt_setpoint(self) -> float:
        return math.acos(max(-1.0, min(1.0, _body_z(self._q_sp)[2])))
