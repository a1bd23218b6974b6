"""Closed loop: PD with oracle boxes on the four trajectories (the issue's regression bounds),
occlusion by the square-wave walls, determinism of a rollout, and pd_tuned reusing pd's log."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import config_with

from vtd3.analysis.metrics import tracking_metrics
from vtd3.loop.evaluation import hand_pd_log, make_controller, make_perception
from vtd3.loop.rollout import COLUMNS, run_rollout

# PD + oracle, seed 0, default config (measured when the foundation landed) with the schema's
# 640 x 360 frames. A change of the physics, the cascade, the camera or the PD that moves a
# metric by more than 25 % fails here. The study renders smaller frames (config.yaml, YOLO's
# input size), where the mask box is coarser (at 416 x 234 the oracle's JrmsY was 16-32 % higher;
# docs/study.md).
CAMERA = {"width": 640, "height": 360}
REFERENCE = {
    "triangular": dict(Xdif=2.567, Ydif=2.409, Zdif=0.010, JvX=0.054, JvY=0.176, JrmsX=0.542,
                       JrmsY=5.978),
    "square": dict(Xdif=1.541, Ydif=5.894, Zdif=0.006, JvX=0.046, JvY=0.188, JrmsX=0.473,
                   JrmsY=4.792),
    "sawtooth": dict(Xdif=1.336, Ydif=7.382, Zdif=0.010, JvX=0.036, JvY=0.215, JrmsX=0.397,
                     JrmsY=5.821),
    "square_wave": dict(Xdif=2.245, Ydif=5.459, Zdif=0.017, JvX=0.114, JvY=0.278, JrmsX=3.055,
                        JrmsY=8.128),
}


def rollout(cfg, trajectory: str, seed: int = 0) -> pd.DataFrame:
    return run_rollout(cfg, trajectory, make_controller(cfg, "pd", {}),
                       make_perception(cfg, "oracle", {}), seed, progress=False)


@pytest.fixture(scope="module")
def pd_oracle() -> dict[str, pd.DataFrame]:
    cfg = config_with(camera=CAMERA)
    return {name: rollout(cfg, name) for name in REFERENCE}


def test_log_follows_the_data_contract(cfg, pd_oracle):
    log = pd_oracle["square"]
    assert list(log.columns) == COLUMNS
    np.testing.assert_allclose(np.diff(log["t"]), cfg.sim.log_period_s, atol=1e-9)
    # The drone's start is jittered by at most 1 % of each coordinate.
    start = log.loc[0, ["drone_x", "drone_y", "drone_z"]].to_numpy(float)
    assert np.all(np.abs(start / np.array(cfg.drone.start) - 1) <= cfg.drone.start_jitter)
    # The command changes only every control period (3 log rows).
    changes = np.flatnonzero(np.diff(log["cmd_vx"]) != 0) + 1
    assert np.all(changes % 3 == 0)


@pytest.mark.parametrize("trajectory", list(REFERENCE))
def test_pd_metrics_regression(pd_oracle, trajectory):
    got = tracking_metrics(pd_oracle[trajectory])
    for name, ref in REFERENCE[trajectory].items():
        assert got[name] == pytest.approx(ref, rel=0.25, abs=0.003), name


@pytest.mark.parametrize("trajectory", list(REFERENCE))
def test_pd_tracks_and_loses_the_car_only_behind_walls(pd_oracle, trajectory):
    log = pd_oracle[trajectory]
    lost = ~log["detected"].astype(bool)
    assert np.all(log.loc[lost, "visible_fraction"] < 0.02)
    if trajectory != "square_wave":
        assert not lost.any()
    # Tracking holds: never more than 10 m off laterally or 17 m off the following distance.
    assert (log["drone_x"] - log["vehicle_x"]).abs().max() < 10.0
    assert (log["vehicle_y"] - log["drone_y"] - 40.0).abs().max() < 17.0


def test_each_square_wave_wall_hides_the_car_once(cfg, pd_oracle):
    """Three separate occlusion intervals in the rendered segmentation, one at each wall."""
    log = pd_oracle["square_wave"]
    hidden = (log["visible_fraction"] < 0.5).to_numpy()
    starts = np.flatnonzero(np.diff(hidden.astype(int)) == 1) + 1
    ends = np.flatnonzero(np.diff(hidden.astype(int)) == -1) + 1
    assert len(starts) == len(ends) == 3
    for wall, a, b in zip(cfg.trajectories["square_wave"].walls, starts, ends, strict=True):
        car_x = log["vehicle_x"].iloc[a:b]
        assert abs(car_x.mean() - wall.x) < wall.width
        assert (b - a) * cfg.sim.log_period_s > 0.5  # hidden for more than half a second
    for name in ("triangular", "square", "sawtooth"):
        assert pd_oracle[name]["visible_fraction"].min() == 1.0


def test_same_seed_same_rollout_and_seed_matters():
    cfg = config_with(camera={"width": 320, "height": 180},
                      trajectories={"short": {"waypoints": [[30, 100], [45, 110]]}},
                      evaluate=["short"])
    a, b, c = rollout(cfg, "short", 3), rollout(cfg, "short", 3), rollout(cfg, "short", 4)
    assert a.to_csv(index=False) == b.to_csv(index=False)
    assert a.loc[0, "drone_x"] != c.loc[0, "drone_x"]


def test_pd_tuned_with_the_hand_gains_is_pds_flight_and_reuses_its_log(tmp_path):
    """The pd_tuned job copies pd's log where the search kept the hand gains
    (evaluation.hand_pd_log): that is only right if flying them gives pd's log, which this
    checks, and only for the hand gains."""
    cfg = config_with(camera={"width": 320, "height": 180},
                      trajectories={"short": {"waypoints": [[30, 100], [45, 110]]}},
                      evaluate=["short"])
    hand, moved = tmp_path / "hand.json", tmp_path / "moved.json"
    hand.write_text('{"kp": [20, 20], "kd": [2, 2]}')
    moved.write_text('{"kp": [20, 20], "kd": [2, 2.5]}')
    pd_log = tmp_path / "pd.csv"
    flown = {}
    for name, gains in (("pd", None), ("hand", hand), ("moved", moved)):
        controller = (make_controller(cfg, "pd", {}) if gains is None
                      else make_controller(cfg, "pd_tuned", {"gains": str(gains)}))
        flown[name] = run_rollout(cfg, "short", controller, make_perception(cfg, "oracle", {}),
                                  5, progress=False).to_csv(index=False)
    assert flown["hand"] == flown["pd"] != flown["moved"]
    pd_log.write_text(flown["pd"])
    assert hand_pd_log(cfg, "pd_tuned", {"gains": str(hand), "pd_log": str(pd_log)}) == str(pd_log)
    assert hand_pd_log(cfg, "pd_tuned", {"gains": str(moved), "pd_log": str(pd_log)}) is None
    # Without pd in the run there is no log to reuse; pd and td3 never copy.
    assert hand_pd_log(cfg, "pd_tuned", {"gains": str(hand)}) is None
    assert hand_pd_log(cfg, "pd", {"pd_log": str(pd_log)}) is None
    with pytest.raises(ValueError, match="needs inputs\\['gains'\\]"):
        hand_pd_log(cfg, "pd_tuned", {"pd_log": str(pd_log)})
