"""The paper's five tracking metrics (Section 4.3.2), on a rollout log sampled every 0.1 s.

    Xdif  = mean |x_drone - x_vehicle|                         lateral error (m)
    Ydif  = mean |y_vehicle - y_drone - 40|                    distance error (m)
    Zdif  = mean |z_drone - 4|                                 altitude error (m)
    Jv    = sqrt( sum (v[i+1] - v[i])^2 / (N - 1) )            velocity jitter (m/s)
    Jrms  = sqrt( sum ((v[i+2] - 2 v[i+1] + v[i]) / dt^2)^2 / (N - 2) )   jerk RMS (m/s^3)

Jv and Jrms are taken on the drone's measured x and y velocity. The paper calls Ydif a
"deviation from 40 m" but prints |y_drone - y_vehicle - 40|, which with the drone behind the car
(y_drone < y_vehicle) would be about 80 m; we use the deviation it describes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

METRICS = ("Xdif", "Ydif", "Zdif", "JvX", "JvY", "JrmsX", "JrmsY")


def velocity_jitter(v: np.ndarray) -> float:
    d = np.diff(v)
    return float(np.sqrt(np.mean(d**2)))


def jerk_rms(v: np.ndarray, dt: float) -> float:
    d2 = (v[2:] - 2 * v[1:-1] + v[:-2]) / dt**2
    return float(np.sqrt(np.mean(d2**2)))


def tracking_metrics(
    log: pd.DataFrame, distance: float = 40.0, altitude: float = 4.0
) -> dict[str, float]:
    """The seven numbers of one rollout; `log` must be sampled uniformly (the rollout's 0.1 s)."""
    if len(log) < 3:
        raise ValueError(f"a rollout log needs at least 3 rows for the jerk metric, got {len(log)}")
    t = log["t"].to_numpy()
    steps = np.diff(t)
    dt = float(np.median(steps))
    if not np.allclose(steps, dt, rtol=1e-6, atol=1e-9):
        raise ValueError("the rollout log is not sampled at a uniform rate")
    return {
        "Xdif": float(np.mean(np.abs(log["drone_x"] - log["vehicle_x"]))),
        "Ydif": float(np.mean(np.abs(log["vehicle_y"] - log["drone_y"] - distance))),
        "Zdif": float(np.mean(np.abs(log["drone_z"] - altitude))),
        "JvX": velocity_jitter(log["drone_vx"].to_numpy()),
        "JvY": velocity_jitter(log["drone_vy"].to_numpy()),
        "JrmsX": jerk_rms(log["drone_vx"].to_numpy(), dt),
        "JrmsY": jerk_rms(log["drone_vy"].to_numpy(), dt),
    }
