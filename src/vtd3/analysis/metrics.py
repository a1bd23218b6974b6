"""The paper's five tracking metrics (Section 4.3.2), on a rollout log sampled every 0.1 s.

    Xdif  = mean |x_drone - x_vehicle|                         lateral error (m)
    Ydif  = mean |y_vehicle - y_drone - 40|                    distance error (m)
    Zdif  = mean |z_drone - 4|                                 altitude error (m)
    Jv    = sqrt( sum (v[i+1] - v[i])^2 / (N - 1) )            velocity jitter (m/s)
    Jrms  = sqrt( sum ((v[i+2] - 2 v[i+1] + v[i]) / dt^2)^2 / (N - 2) )   jerk RMS (m/s^3)

Jv and Jrms are taken on the drone's measured x and y velocity. Beside them, the car's own
(CAR_METRICS: car_JvX, car_JvY, car_JrmsX, car_JrmsY; `car_smoothness`), the same two functions
on the car's velocity: what a perfect follower would score, the room each smoothness number has.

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

import math
import os
from pathlib import Path

import numpy as np
import pandas as pd

from vtd3.jobs import read_checked_csv

METRICS = ("Xdif", "Ydif", "Zdif", "JvX", "JvY", "JrmsX", "JrmsY")
CAR_METRICS = ("car_JvX", "car_JvY", "car_JrmsX", "car_JrmsY")
DIAGNOSTICS = ("chatter_x", "chatter_y", "flips_x", "flips_y", "seen", "seen_visible")
VISIBLE = 0.5  # visible fraction of the car above which a lost target counts against perception
# The rollout log's columns the metrics read, and those of them that are never NaN (s1, s2 and
# the box are NaN while the car is not seen, so a NaN there is no sign of a cut row).
LOG_COLUMNS = ("t", "vehicle_x", "vehicle_y", "drone_x", "drone_y", "drone_z", "drone_vx",
               "drone_vy", "cmd_vx", "cmd_vy", "detected", "visible_fraction")


class RolloutLogError(ValueError):
    """A rollout CSV is missing, empty, cut short or not a rollout log; the message names it."""


def _numbers(values: pd.Series) -> np.ndarray:
    """A column as floats, NaN where a cell is no number; `detected` is written True / False,
    which pandas reads as text once a cut row leaves a NaN among them."""
    if not (pd.api.types.is_numeric_dtype(values) or pd.api.types.is_bool_dtype(values)):
        words = {"True": 1.0, "False": 0.0}
        values = pd.to_numeric(values.map(lambda v: words.get(v, v) if isinstance(v, str)
                                          else v), errors="coerce")
    return values.to_numpy(dtype=float)


def rollout_rows(duration_s: float, end_hold_s: float, control_period_s: float,
                 rows_per_step: int) -> int:
    """Rows of a whole rollout log: `run_rollout` flies ceil((duration + hold) / period) control
    steps and logs `rows_per_step` rows in each, so a shorter file lost its tail."""
    return math.ceil((duration_s + end_hold_s) / control_period_s) * rows_per_step


def read_rollout_log(path: str | os.PathLike[str], expected_rows: int | None = None
                     ) -> pd.DataFrame:
    """Read one rollout log for the metrics, refusing a file that a finished rollout cannot have
    written: none, empty, without the columns the metrics read, with a non-numeric or NaN value
    in them (a row cut mid-line), a t column that is not one uniform step from 0, or (with
    `expected_rows`) fewer or more rows than the rollout logs. The metrics of such a file would
    be numbers that look right, so each raises RolloutLogError naming the file."""
    path = Path(path)
    log = read_checked_csv(path, "rollout log", LOG_COLUMNS, RolloutLogError)
    if len(log) < 3:
        raise RolloutLogError(f"rollout log {path} has {len(log)} rows; the jerk metric needs 3")
    for column in LOG_COLUMNS:
        bad = np.flatnonzero(~np.isfinite(_numbers(log[column])))
        if len(bad):
            raise RolloutLogError(
                f"rollout log {path}: column {column} is not a finite number on {len(bad)} "
                f"row(s), first on data row {bad[0] + 1} ({str(log[column].iloc[bad[0]])!r}); "
                "the file was cut or damaged")
    t = log["t"].to_numpy(dtype=float)
    steps = np.diff(t)
    dt = float(np.median(steps))
    uneven = np.flatnonzero(~np.isclose(steps, dt, rtol=1e-6, atol=1e-9))
    if t[0] != 0.0 or dt <= 0 or len(uneven):
        where = f"data row {uneven[0] + 2} (t = {t[uneven[0] + 1]:g})" if len(uneven) else \
            f"its start (t = {t[0]:g})"
        raise RolloutLogError(f"rollout log {path}: t is not sampled uniformly from 0 (step "
                              f"{dt:g} s) at {where}")
    if expected_rows is not None and len(log) != expected_rows:
        raise RolloutLogError(f"rollout log {path} has {len(log)} rows, the rollout logs "
                              f"{expected_rows}: the file was cut short or is another run's")
    return log


def velocity_jitter(v: np.ndarray) -> float:
    d = np.diff(v)
    return float(np.sqrt(np.mean(d**2)))


def jerk_rms(v: np.ndarray, dt: float) -> float:
    d2 = (v[2:] - 2 * v[1:-1] + v[:-2]) / dt**2
    return float(np.sqrt(np.mean(d2**2)))


def _log_step(log: pd.DataFrame, rows: int) -> float:
    """The log's time step; a ValueError unless it has the `rows` the jerk metric needs of it
    and is sampled uniformly (the metrics' differences assume one step throughout)."""
    if len(log) < rows:
        raise ValueError(f"a rollout log needs at least {rows} rows for the jerk metric, got "
                         f"{len(log)}")
    steps = np.diff(log["t"].to_numpy())
    dt = float(np.median(steps))
    if not np.allclose(steps, dt, rtol=1e-6, atol=1e-9):
        raise ValueError("the rollout log is not sampled at a uniform rate")
    return dt


def tracking_metrics(
    log: pd.DataFrame, distance: float = 40.0, altitude: float = 4.0
) -> dict[str, float]:
    """The seven numbers of one rollout; `log` must be sampled uniformly (the rollout's 0.1 s)."""
    dt = _log_step(log, 3)
    return {
        "Xdif": float(np.mean(np.abs(log["drone_x"] - log["vehicle_x"]))),
        "Ydif": float(np.mean(np.abs(log["vehicle_y"] - log["drone_y"] - distance))),
        "Zdif": float(np.mean(np.abs(log["drone_z"] - altitude))),
        "JvX": velocity_jitter(log["drone_vx"].to_numpy()),
        "JvY": velocity_jitter(log["drone_vy"].to_numpy()),
        "JrmsX": jerk_rms(log["drone_vx"].to_numpy(), dt),
        "JrmsY": jerk_rms(log["drone_vy"].to_numpy(), dt),
    }


def car_smoothness(log: pd.DataFrame) -> dict[str, float]:
    """The car's own JvX, JvY, JrmsX and JrmsY (CAR_METRICS) on one rollout: a drone matching
    the car's velocity exactly would score these, the floor beside each of the drone's
    smoothness numbers that shows how much room its claim has. The log holds the car's positions,
    not its velocity: the velocity is their forward difference over the log step, one value per
    step (hence one row more than the drone's metrics need)."""
    dt = _log_step(log, 4)
    vx, vy = (np.diff(log[f"vehicle_{axis}"].to_numpy()) / dt for axis in ("x", "y"))
    return {"car_JvX": velocity_jitter(vx), "car_JvY": velocity_jitter(vy),
            "car_JrmsX": jerk_rms(vx, dt), "car_JrmsY": jerk_rms(vy, dt)}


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
