"""Rollout videos: a rollout replayed with its seed, perception and controller, drawn step by step.

Each control step gives one frame: the drone's camera view with the box perception reported, its
track id, the state (s1, s2) and the command, above a plan view of the car and the drone so far
(walls, and the goal 40 m behind the car). Several runs of one trajectory play side by side (PD |
TD3 | TD3 (paper)), in lockstep, since every rollout of a trajectory has the same number of
control steps.

The replay is the rollout's own loop (`control_steps` in src/vtd3/loop/rollout.py) with the same
seed: its log must equal the rollout's CSV, or the video would show another flight than the one the
metrics were computed on; a difference raises ReplayError. Frames are drawn with OpenCV (about a
millisecond a frame, no font file: the Hershey fonts are built in) and encoded to H.264 by the
ffmpeg that imageio-ffmpeg bundles, so nothing is downloaded (docs/study.md, "Rollout videos").
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import imageio.v2 as imageio
import numpy as np
import pandas as pd

from vtd3.config import Config
from vtd3.jobs import atomic_path
from vtd3.loop.evaluation import make_controller, make_perception
from vtd3.loop.rollout import COLUMNS, Controller, Step, control_steps, log_table
from vtd3.perception.base import PerceptionFactory

# RGB, chosen apart from the scene (green ground, red car, grey walls, white sky): the test finds
# the box by its colour.
BOX = (255, 0, 255)
TEXT = (255, 255, 255)
LOST = (255, 80, 80)
CAR = (210, 30, 30)
DRONE = (30, 90, 230)
GOAL = (0, 150, 0)
WALL = (110, 110, 110)
GRID = (222, 222, 222)
PAPER = (250, 250, 250)
INK = (40, 40, 40)
FONT = cv2.FONT_HERSHEY_SIMPLEX
GRID_M = 10.0  # plan-view grid and scale bar (m), at least
MARGIN_M = 5.0
# H.264 at constant quality, yuv420p (plays in every browser: the HTML report embeds the
# side-by-side videos). The ground's noisy texture is what costs bits: crf 28 keeps the box,
# the lines and the text sharp at about 6 kB a 320 x 360 frame (crf 18: 15 kB), and x264's
# veryfast preset encodes it in a quarter of the default's time at the same size (docs/study.md).
CRF = 28
PRESET = "veryfast"

_X, _Y = COLUMNS.index("drone_x"), COLUMNS.index("drone_y")
_CAR_X, _CAR_Y = COLUMNS.index("vehicle_x"), COLUMNS.index("vehicle_y")
_T = COLUMNS.index("t")
LABELS = {"pd": "PD", "pd_tuned": "PD tuned", "pi": "PI", "pi_tuned": "PI tuned", "td3": "TD3",
          "td3_paper": "TD3 (paper)"}


class ReplayError(RuntimeError):
    """The replay flew another rollout than the one logged: the loop is not deterministic, or
    the log is of another config, seed or model."""


@dataclass(frozen=True)
class Run:
    """One rollout to replay: the label drawn on it, a fresh controller, and its logged CSV."""

    label: str
    controller: Controller
    log_csv: Path


def read_log(path: str | os.PathLike[str]) -> pd.DataFrame:
    """A rollout CSV. pandas 3 parses each float back to the exact value `to_csv` wrote (its
    shortest round-trip repr), so the replay's log can be compared bit for bit."""
    return pd.read_csv(path)


def first_difference(replay: pd.DataFrame, logged: pd.DataFrame) -> str | None:
    """Where `replay` first differs from `logged` (exact equality, NaN equal to NaN), or None."""
    if list(replay.columns) != list(logged.columns):
        return f"columns {list(replay.columns)} against {list(logged.columns)}"
    if len(replay) != len(logged):
        return f"{len(replay)} rows against {len(logged)}"
    for column in replay.columns:
        a, b = replay[column].to_numpy(), logged[column].to_numpy()
        same = (a == b) | (pd.isna(a) & pd.isna(b))
        if not same.all():
            i = int(np.argmin(same))
            return (f"row {i} (t = {replay['t'].iloc[i]:g} s), column {column}: replay "
                    f"{a[i]!r}, log {b[i]!r}")
    return None


def _text(img: np.ndarray, text: str, org: tuple[int, int], scale: float,
          color: tuple[int, int, int] = TEXT) -> None:
    cv2.putText(img, text, org, FONT, scale, color, max(1, round(scale * 2)), cv2.LINE_AA)


def _scale(width: int) -> float:
    """Font scale: the Hershey font's 0.33 is the smallest legible size (at 320 px wide)."""
    return max(0.33, 0.45 * width / 640)


def _line(scale: float) -> int:
    """Baseline spacing of the text lines (px)."""
    return round(26 * scale) + 3


def camera_panel(step: Step, label: str, t: float) -> np.ndarray:
    """The camera frame with the reported box, its track id, (s1, s2) and the command, the text
    on a darkened band at the top (legible on sky, ground and walls alike)."""
    img = np.ascontiguousarray(step.frame.rgb).copy()
    h, w = img.shape[:2]
    scale = _scale(w)
    line = _line(scale)
    det = step.detection
    if det is not None:
        b = det.box
        thick = max(2, round(w / 320))
        cv2.rectangle(img, (round(b.x1), round(b.y1)), (round(b.x2) - 1, round(b.y2) - 1), BOX,
                      thick)
        _text(img, f"id {det.track_id}", (round(b.x1), round(b.y2) + line), scale, BOX)
    vx, vy = (float(v) for v in step.command)
    lines = [(f"{label}  t {t:5.1f} s", TEXT)]
    if step.state is None:
        lines.append(("no target", LOST))
    else:
        lines.append((f"s1 {step.state[0]:+.3f}  s2 {step.state[1]:+.3f}", TEXT))
    lines.append((f"cmd vx {vx:+.2f}  vy {vy:+.2f} m/s", TEXT))
    band = line * len(lines) + line // 3
    img[:band] = (img[:band] * 0.4).astype(np.uint8)
    for k, (text, color) in enumerate(lines):
        _text(img, text, (4, line * (k + 1) - 2), scale, color)
    return img


class PlanView:
    """The top-down view: world (x, y) in metres to the pixels of a w x h panel, one scale on
    both axes, +y up. Its extent holds the trajectory, its walls and every logged position of
    the runs shown, so the whole flight stays in view and side-by-side panels share a scale."""

    def __init__(self, cfg: Config, trajectory: str, logs: Sequence[pd.DataFrame],
                 size: tuple[int, int]) -> None:
        self.w, self.h = size
        self.distance = cfg.sim.desired_distance
        traj = cfg.trajectories[trajectory]
        xs = [x for x, _ in traj.waypoints] + [v for log in logs for v in log["vehicle_x"]]
        ys = [y for _, y in traj.waypoints] + [v for log in logs for v in log["vehicle_y"]]
        xs += [v for log in logs for v in log["drone_x"]]
        ys += [v for log in logs for v in log["drone_y"]]
        for wall in traj.walls:
            xs += [wall.x - wall.width / 2, wall.x + wall.width / 2]
            ys += [wall.y - wall.thickness / 2, wall.y + wall.thickness / 2]
        x0, x1 = min(xs) - MARGIN_M, max(xs) + MARGIN_M
        y0, y1 = min(ys) - MARGIN_M, max(ys) + MARGIN_M
        self.m = min(self.w / (x1 - x0), self.h / (y1 - y0))  # pixels per metre
        # Centred: the unused extent split on both sides.
        self.cx, self.cy = (x0 + x1) / 2, (y0 + y1) / 2
        self.scale = _scale(self.w)
        self.background = self._background(traj.walls, (x0, x1, y0, y1))

    def px(self, x: float | np.ndarray, y: float | np.ndarray) -> np.ndarray:
        """Pixel (column, row) of world (x, y), as int32 (OpenCV's points)."""
        col = self.w / 2 + (np.asarray(x) - self.cx) * self.m
        row = self.h / 2 - (np.asarray(y) - self.cy) * self.m
        return np.stack([col, row], axis=-1).round().astype(np.int32)

    def _grid_m(self) -> float:
        """Grid and scale-bar step: 10 m, or the next 2-5-10 step that leaves 20 px between lines
        (a policy that flees the car stretches the view over hundreds of metres)."""
        steps = (GRID_M * f * 10**k for k in range(7) for f in (1, 2, 5))
        return next(step for step in steps if step * self.m >= 20)

    def _background(self, walls: Sequence, extent: tuple[float, float, float, float]
                    ) -> np.ndarray:
        img = np.full((self.h, self.w, 3), PAPER, dtype=np.uint8)
        x0, x1, y0, y1 = extent
        # Past the extent by half the unused width or height, so the lines fill the panel.
        pad_x, pad_y = self.w / self.m, self.h / self.m
        step = self._grid_m()
        for gx in np.arange(math.floor((x0 - pad_x) / step) * step, x1 + pad_x, step):
            cv2.line(img, tuple(self.px(gx, y0 - pad_y)), tuple(self.px(gx, y1 + pad_y)), GRID, 1)
        for gy in np.arange(math.floor((y0 - pad_y) / step) * step, y1 + pad_y, step):
            cv2.line(img, tuple(self.px(x0 - pad_x, gy)), tuple(self.px(x1 + pad_x, gy)), GRID, 1)
        for wall in walls:
            a = self.px(wall.x - wall.width / 2, wall.y + wall.thickness / 2)
            b = self.px(wall.x + wall.width / 2, wall.y - wall.thickness / 2)
            cv2.rectangle(img, tuple(a), tuple(b), WALL, -1)
        # Scale bar, bottom right, its length in metres right-aligned above it.
        bar = round(step * self.m)
        end = (self.w - 6, self.h - 6)
        cv2.line(img, (end[0] - bar, end[1]), end, INK, 2)
        label = f"{step:g} m"
        (width, _), _ = cv2.getTextSize(label, FONT, self.scale, 1)
        cv2.putText(img, label, (end[0] - width, end[1] - 5), FONT, self.scale, INK, 1,
                    cv2.LINE_AA)
        return img

    def draw(self, rows: Sequence[Sequence[float]], upto: int) -> np.ndarray:
        """Car and drone paths over rows[: upto + 1], their positions at row `upto`, and the
        goal: the point `desired_distance` behind the car along -y (Ydif's target)."""
        img = self.background.copy()
        shown = np.asarray([[r[_CAR_X], r[_CAR_Y], r[_X], r[_Y]] for r in rows[: upto + 1]])
        car, drone = self.px(shown[:, 0], shown[:, 1]), self.px(shown[:, 2], shown[:, 3])
        thick = max(1, round(self.w / 320))
        cv2.polylines(img, [car.reshape(-1, 1, 2)], False, CAR, thick, cv2.LINE_AA)
        cv2.polylines(img, [drone.reshape(-1, 1, 2)], False, DRONE, thick, cv2.LINE_AA)
        gx, gy = shown[-1, 0], shown[-1, 1] - self.distance
        goal = tuple(self.px(gx, gy))
        cv2.drawMarker(img, goal, GOAL, cv2.MARKER_CROSS, 6 + 4 * thick, thick + 1)
        radius = 2 + 2 * thick
        cv2.circle(img, tuple(car[-1]), radius, CAR, -1, cv2.LINE_AA)
        cv2.circle(img, tuple(drone[-1]), radius, DRONE, -1, cv2.LINE_AA)
        line = _line(self.scale)
        legend = [("car", CAR), ("drone", DRONE), (f"goal: {self.distance:g} m behind", GOAL)]
        for k, (text, color) in enumerate(legend):
            cv2.putText(img, text, (4, line * (k + 1)), FONT, self.scale, color, 1, cv2.LINE_AA)
        return img


def _even(img: np.ndarray) -> np.ndarray:
    """Pad to even width and height with black: H.264 in yuv420p needs both even."""
    h, w = img.shape[:2]
    return np.pad(img, ((0, h % 2), (0, w % 2), (0, 0)))


def write_video(cfg: Config, trajectory: str, runs: Sequence[Run], perception: PerceptionFactory,
                seed: int, out: str | os.PathLike[str], threads: int = 1,
                progress: bool = False) -> int:
    """Replay each of `runs` on `trajectory` with `seed` and write them side by side to `out`
    (MP4, H.264, one frame per control step at the control rate). Returns the frame count.
    Raises ReplayError, and leaves no file, when a replay's log differs from its CSV."""
    logs = [read_log(run.log_csv) for run in runs]
    plan = PlanView(cfg, trajectory, logs, (cfg.camera.width, cfg.camera.height))
    rows: list[list[list[float]]] = [[] for _ in runs]
    episodes = [
        control_steps(cfg, trajectory, run.controller, perception, seed, run_rows, progress)
        for run, run_rows in zip(runs, rows, strict=True)
    ]
    frames = 0
    with atomic_path(out) as tmp:
        writer = imageio.get_writer(
            tmp, format="FFMPEG", mode="I", fps=1.0 / cfg.sim.control_period_s,
            codec="libx264", pixelformat="yuv420p", quality=None, macro_block_size=1,
            ffmpeg_log_level="error",
            output_params=["-crf", str(CRF), "-preset", PRESET, "-threads", str(threads),
                           "-movflags", "+faststart"])
        with writer:
            for steps in zip(*episodes, strict=True):
                panels = []
                for run, step, run_rows in zip(runs, steps, rows, strict=True):
                    t = run_rows[step.row][_T]
                    panels.append(np.vstack([camera_panel(step, run.label, t),
                                             plan.draw(run_rows, step.row)]))
                writer.append_data(_even(np.hstack(panels)))
                frames += 1
        for run, run_rows, logged in zip(runs, rows, logs, strict=True):
            where = first_difference(log_table(run_rows), logged)
            if where is not None:
                raise ReplayError(f"the replay of {run.log_csv} ({run.label}, seed {seed}) "
                                  f"differs from it at {where}")
    return frames


def rollout_video(cfg: Config, trajectory: str, seed: int, logs: Mapping[str, str | os.PathLike],
                  perception: str, inputs: Mapping[str, object], out: str | os.PathLike[str],
                  threads: int = 1, device: str = "cpu") -> int:
    """The video job: replay the controllers named in `logs` (name -> its rollout CSV, in the
    order they are shown) with the configured perception, their models in `inputs` (each
    TD3's as {name}_model where several are shown, else as model), on torch `device` (the
    rollouts'; vtd3.loop.evaluation resolves it)."""

    def own(name: str) -> Mapping[str, object]:
        model = inputs.get(f"{name}_model")
        return inputs if model is None else {"model": model}

    runs = [Run(LABELS[name], make_controller(cfg, name, own(name), device), Path(path))
            for name, path in logs.items()]
    return write_video(cfg, trajectory, runs,
                       make_perception(cfg, perception, inputs, device, threads), seed, out,
                       threads)
