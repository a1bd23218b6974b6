"""One closed-loop episode on a car trajectory, logged as a table (the data contracts of
docs/architecture.md).

Every control period (0.3 s): render the camera frame, ask the perception for the target, turn
its box into (s1, s2), let the controller choose (vx, vy), and fly that setpoint for the period.
A row is logged every 0.1 s of simulated time with the latest perception and command.

A perception that looks at no frame (`renders` False: the projected box of the PD gain search,
`analysis/pd_search.py`) gets none: no frame is rendered, which makes a step cost its physics
alone, and the log's visible_fraction is NaN (nothing measured it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import pandas as pd
from tqdm import tqdm

from vtd3.config import Config, Trajectory
from vtd3.perception.base import Detection, PerceptionFactory
from vtd3.perception.state import StateReference
from vtd3.sim.camera import Frame
from vtd3.sim.flight import Flight, Sample
from vtd3.sim.trajectories import CarPath

COLUMNS = [
    "t", "vehicle_x", "vehicle_y", "vehicle_z", "vehicle_yaw",
    "drone_x", "drone_y", "drone_z", "drone_vx", "drone_vy", "drone_vz",
    "roll", "pitch", "yaw", "cmd_vx", "cmd_vy", "s1", "s2", "detected", "track_id",
    "bbox_x1", "bbox_y1", "bbox_x2", "bbox_y2", "confidence", "visible_fraction",
]

Controller = Callable[[tuple[float, float] | None], np.ndarray]


@dataclass
class _Latest:
    """What the last control step saw and commanded; repeated on the rows until the next one."""

    detection: Detection | None = None
    state: tuple[float, float] | None = None
    command: np.ndarray | None = None
    visible_fraction: float = 0.0


@dataclass(frozen=True)
class Step:
    """One control step as the loop saw it, for a replay to draw (src/vtd3/loop/video.py): the frame
    (None where the perception renders nothing), what perception reported, the state and the
    command flown for the period. `row` is the index in the log of the row logged at the
    frame's time (the period's first)."""

    frame: Frame | None
    detection: Detection | None
    state: tuple[float, float] | None
    command: np.ndarray
    row: int


def control_steps(
    cfg: Config,
    trajectory: str | Trajectory,
    controller: Controller,
    perception: PerceptionFactory,
    seed: int,
    rows: list[list[float]],
    progress: bool = True,
) -> Iterator[Step]:
    """Fly `controller` on `trajectory` (a name of `cfg.trajectories`, or a path of its own
    such as a PD tuning path), appending the log's rows (one per 0.1 s) to `rows` and yielding
    each control step once its period is flown. The one loop of a rollout: the job drains it
    (run_rollout), a video replays it with the same seed and draws each step."""
    if isinstance(trajectory, str):
        trajectory = cfg.trajectories[trajectory]
    path = CarPath(trajectory, cfg.vehicle)
    flight = Flight(cfg, trajectory.walls)
    try:
        rng = np.random.default_rng(seed)
        flight.reset(path.pose, rng)
        sensor = perception(flight)
        sensor.reset()
        # S_des as the perception sees boxes: rendered, or projected where it renders nothing.
        reference = StateReference(
            x_des=cfg.camera.width / 2,
            S_des=flight.reference_area(path.pose(0.0), cfg.sim.desired_distance,
                                        projected=not sensor.renders),
        )
        latest = _Latest(command=np.zeros(2))

        def log(sample: Sample) -> None:
            rows.append(_row(sample, latest))

        n_steps = math.ceil((path.duration + cfg.sim.end_hold_s) / cfg.sim.control_period_s)
        for _ in tqdm(range(n_steps), desc=f"rollout {trajectory.name}", disable=not progress,
                      leave=False):
            if sensor.renders:
                frame = flight.render()
                latest.detection = sensor.observe(frame)
                visible = int(np.count_nonzero(frame.seg == flight.uid))
                latest.visible_fraction = flight.world.visible_fraction(visible)
            else:
                frame = None
                latest.detection = sensor.observe(None)
                latest.visible_fraction = math.nan
            latest.state = None if latest.detection is None else reference.state(
                latest.detection.box)
            latest.command = np.asarray(controller(latest.state), dtype=float)
            first_row = len(rows)
            flight.fly(float(latest.command[0]), float(latest.command[1]), log)
            yield Step(frame, latest.detection, latest.state, latest.command, first_row)
    finally:
        flight.close()


def log_table(rows: list[list[float]]) -> pd.DataFrame:
    """The rollout log (docs/architecture.md) of the rows `control_steps` appended."""
    return pd.DataFrame(rows, columns=COLUMNS)


def run_rollout(
    cfg: Config,
    trajectory: str | Trajectory,
    controller: Controller,
    perception: PerceptionFactory,
    seed: int,
    progress: bool = True,
) -> pd.DataFrame:
    """Fly `controller` on `trajectory` and return the log (one row per 0.1 s)."""
    rows: list[list[float]] = []
    for _ in control_steps(cfg, trajectory, controller, perception, seed, rows, progress):
        pass
    return log_table(rows)


def _row(sample: Sample, latest: _Latest) -> list[float]:
    car, drone = sample.car, sample.drone
    roll, pitch, yaw = drone.euler
    det = latest.detection
    box = det.box if det is not None else None
    s1, s2 = latest.state if latest.state is not None else (math.nan, math.nan)
    return [
        round(sample.t, 6), car.x, car.y, 0.0, car.yaw,
        *drone.position, *drone.velocity,
        roll, pitch, yaw, float(latest.command[0]), float(latest.command[1]), s1, s2,
        det is not None, det.track_id if det is not None else -1,
        *(
            (box.x1, box.y1, box.x2, box.y2) if box is not None
            else (math.nan, math.nan, math.nan, math.nan)
        ),
        det.confidence if det is not None else math.nan,
        latest.visible_fraction,
    ]
