"""The paper's five tracking metrics (Section 4.3.2), on a rollout log sampled every 0.1 s.

    Xdif  = mean |x_drone - x_vehicle|                         lateral error (m)
    Ydif  = mean |y_vehicle - y_drone - 40|                    distance error (m)
    Zdif  = mean |z_drone - 4|                                 altitude error (m)
    Jv    = sqrt( sum (v[i+1] - v[i])^2 / (N - 1) )            velocity jitter (m/s)
    Jrms  = sqrt( sum ((v[i+2] - 2 v[i+1] + v[i]) / dt^2)^2 / (N - 2) )   jerk RMS (m/s^3)

Jv and Jrms are taken on the drone's measured x and y velocity.

Diagnostics beside them (not the paper's; `command_diagnostics`), on the command the controller
gave at each control step: its RMS change per step on each axis (chatter_x, chatter_y, m/s)
and the share of successive changes that flip sign (flips_x, flips_y; a command alternating
between two values scores 1, a random walk about 0.5, a smooth one near 0), and the share of
log rows with the target seen (seen) and seen while at least half of the car was visible
(seen_visible: what a wall does not excuse). The paper calls Ydif a
"deviation from 40 m" but prints |y_drone - y_vehicle - 40|, which with the drone behind the car
(y_drone < y_vehicle) would be about 80 m; we use the deviation it describes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

METRICS = ("Xdif", "Ydif", "Zdif", "JvX", "JvY", "JrmsX", "JrmsY")
DIAGNOSTICS = ("chatter_x", "chatter_y", "flips_x", "flips_y", "seen", "seen_visible")
VISIBLE = 0.5  # visible fraction of the car above which a lost target counts against perception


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


def sign_flips(changes: np.ndarray) -> float:
    """Share of successive nonzero changes whose signs differ (NaN with fewer than two)."""
    nonzero = changes[np.abs(changes) > 1e-9]
    if len(nonzero) < 2:
        return float("nan")
    return float(np.mean(np.sign(nonzero[1:]) != np.sign(nonzero[:-1])))


def command_diagnostics(log: pd.DataFrame, rows_per_step: int) -> dict[str, float]:
    """Chatter and visibility of one rollout; the command is read on the first row of every
    control step (`rows_per_step` = control period / log period), where it was set."""
    out: dict[str, float] = {}
    for axis in ("x", "y"):
        changes = np.diff(log[f"cmd_v{axis}"].to_numpy()[::rows_per_step])
        out[f"chatter_{axis}"] = float(np.sqrt(np.mean(changes**2))) if len(changes) else 0.0
        out[f"flips_{axis}"] = sign_flips(changes)
    detected = log["detected"].astype(bool)
    visible = log["visible_fraction"] >= VISIBLE
    out["seen"] = float(detected.mean())
    out["seen_visible"] = float(detected[visible].mean()) if visible.any() else float("nan")
    return out
