"""Rollout videos: the replay flies exactly the logged rollout (the determinism check of the whole
loop), and the video has a frame per control step that shows the logged box where it was."""

from __future__ import annotations

import math
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pandas as pd
import pytest
from conftest import ROOT

from vtd3.config import load_config, merge, read_yaml
from vtd3.loop.evaluation import make_controller, make_perception
from vtd3.loop.rollout import control_steps, log_table, run_rollout
from vtd3.loop.video import ReplayError, Run, first_difference, read_log, write_video
from vtd3.sim.trajectories import CarPath

# One 20 m leg along +x behind an 8 m wall 5 m in front of the car's path: the car is hidden
# from the drone 40 m behind for a few seconds mid-leg, seen before and after.
SHORT = {"waypoints": [[30, 100], [50, 100]], "walls": [{"x": 40, "y": 95}]}


@pytest.fixture(scope="module")
def cfg():
    """The smoke config (320 x 180, oracle perception) with the short trajectory."""
    raw = read_yaml(ROOT / "config" / "config.yaml", ROOT / "config" / "smoke.yaml")
    return load_config(merge(raw, {"trajectories": {"short": SHORT}}))


def pd_controller(cfg):
    return make_controller(cfg, "pd", {})


@pytest.fixture(scope="module")
def rollout_csv(cfg, tmp_path_factory) -> Path:
    """The rollout job's CSV, written as workflow/scripts/rollout.py writes it."""
    log = run_rollout(cfg, "short", pd_controller(cfg), make_perception(cfg, "oracle", {}), 0,
                      progress=False)
    path = tmp_path_factory.mktemp("rollout") / "seed0.csv"
    log.to_csv(path, index=False)
    return path


@pytest.fixture(scope="module")
def n_steps(cfg) -> int:
    path = CarPath(cfg.trajectories["short"], cfg.vehicle)
    return math.ceil((path.duration + cfg.sim.end_hold_s) / cfg.sim.control_period_s)


@pytest.fixture(scope="module")
def video(cfg, rollout_csv, tmp_path_factory) -> tuple[Path, int]:
    out = tmp_path_factory.mktemp("video") / "short" / "pd" / "seed0.mp4"
    frames = write_video(cfg, "short", [Run("PD", pd_controller(cfg), rollout_csv)],
                         make_perception(cfg, "oracle", {}), 0, out)
    return out, frames


def decode(path: Path) -> list[np.ndarray]:
    """Every frame, in order (read through: imageio's seek by frame index is not exact)."""
    with imageio.get_reader(path) as reader:
        return [frame for frame in reader]  # list() asks len(): inf for a stream


def test_the_replay_equals_the_rollout_csv_exactly(cfg, rollout_csv, n_steps):
    rows: list[list[float]] = []
    steps = list(control_steps(cfg, "short", pd_controller(cfg),
                               make_perception(cfg, "oracle", {}), 0, rows, progress=False))
    replay, logged = log_table(rows), read_log(rollout_csv)
    assert len(steps) == n_steps and len(replay) == 3 * n_steps == len(logged)
    # Every value of every row, bit for bit (NaN where the car is hidden on both).
    pd.testing.assert_frame_equal(replay, logged, check_exact=True)
    assert first_difference(replay, logged) is None
    # The wall hides the car for part of the leg: the replay lost and found it where the log did.
    hidden = ~logged["detected"]
    assert 0 < hidden.sum() < len(logged) / 2
    # Each step's row is the one logged at its frame's time, carrying its command and state.
    for step in steps:
        row = logged.iloc[step.row]
        assert (row["cmd_vx"], row["cmd_vy"]) == tuple(step.command)
        assert (step.detection is None) == (not row["detected"])


def test_a_replay_of_another_flight_is_refused_and_leaves_no_video(cfg, rollout_csv, tmp_path):
    logged = read_log(rollout_csv)
    logged.loc[100, "drone_x"] = np.nextafter(logged.loc[100, "drone_x"], np.inf)  # one ulp
    other = tmp_path / "other.csv"
    logged.to_csv(other, index=False)
    out = tmp_path / "seed0.mp4"
    with pytest.raises(ReplayError, match=r"row 100 \(t = 10 s\), column drone_x"):
        write_video(cfg, "short", [Run("PD", pd_controller(cfg), other)],
                    make_perception(cfg, "oracle", {}), 0, out)
    assert list(tmp_path.iterdir()) == [other]


def test_the_video_has_a_frame_per_control_step_at_the_control_rate(cfg, video, n_steps):
    path, frames = video
    assert frames == n_steps
    with imageio.get_reader(path) as reader:
        fps = reader.get_meta_data()["fps"]
    # imageio-ffmpeg passes the rate to ffmpeg with two decimals: 3.33 for 1 / 0.3 s.
    assert fps == pytest.approx(1 / cfg.sim.control_period_s, abs=0.005)
    decoded = decode(path)
    assert len(decoded) == n_steps
    # The camera view (320 x 180) above the plan view of the same size.
    assert {f.shape for f in decoded} == {(2 * cfg.camera.height, cfg.camera.width, 3)}
    # Small: H.264 at crf 28 (docs/study.md); a frame is well under its 173 kB of raw pixels.
    assert path.stat().st_size / n_steps < 20_000


def magenta(rgb: np.ndarray) -> np.ndarray:
    """Pixels of the box colour (255, 0, 255) after H.264: nothing else in the scene is."""
    r, g, b = (rgb[..., k].astype(int) for k in range(3))
    return (r > 150) & (b > 150) & (g < 110)


def test_a_frame_shows_the_box_where_the_log_says(cfg, video, rollout_csv):
    path, _ = video
    logged = read_log(rollout_csv)
    first_rows = logged.iloc[::3].reset_index(drop=True)  # the row at each frame's time
    frames = decode(path)
    h = cfg.camera.height
    seen = np.flatnonzero(first_rows["detected"].to_numpy())
    unseen = np.flatnonzero(~first_rows["detected"].to_numpy())
    assert len(seen) > 10 and len(unseen) > 2
    for i in seen[[0, len(seen) // 2, -1]]:
        box = first_rows.loc[i, ["bbox_x1", "bbox_y1", "bbox_x2", "bbox_y2"]].to_numpy(float)
        x1, y1, x2, y2 = (int(round(v)) for v in box)
        mask = magenta(frames[i][:h])
        rows, cols = np.nonzero(mask)
        # The outline's top-left corner is at the logged (x1, y1), within its 2 px line.
        assert abs(rows.min() - y1) <= 2 and abs(cols.min() - x1) <= 2, (i, box)
        # Its top edge spans the box: the colour on (almost) every pixel from x1 to x2.
        top = mask[max(y1 - 1, 0):y1 + 2, x1:x2].any(axis=0)
        assert top.mean() > 0.9, (i, box)
        # The inside of the box is the scene, not the outline.
        inside = mask[y1 + 3:y2 - 3, x1 + 3:x2 - 3]
        assert inside.size == 0 or inside.mean() < 0.05
    # Where the wall hides the car, no box is drawn.
    for i in unseen[[0, -1]]:
        assert not magenta(frames[i][:h]).any(), i


def test_runs_play_side_by_side_in_lockstep(cfg, rollout_csv, tmp_path, n_steps):
    out = tmp_path / "pd_vs_pd.mp4"
    runs = [Run("PD", pd_controller(cfg), rollout_csv), Run("PD 2", pd_controller(cfg),
                                                            rollout_csv)]
    assert write_video(cfg, "short", runs, make_perception(cfg, "oracle", {}), 0, out) == n_steps
    frame = decode(out)[n_steps // 2]
    assert frame.shape == (2 * cfg.camera.height, 2 * cfg.camera.width, 3)
    # The same seed and controller fly the same flight: both camera views are alike, apart
    # from the label.
    w, h = cfg.camera.width, cfg.camera.height
    left, right = frame[h // 4:h, :w].astype(int), frame[h // 4:h, w:].astype(int)
    assert np.abs(left - right).mean() < 3
