"""The PD gain search (analysis/pd_search.py): the optimiser on a toy objective with a known
constrained optimum, determinism, the tuning paths, the gains file and the pd_tuned controller
that reads it, and Fig. 18's grid."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pandas as pd
import pytest
from conftest import config_with
from matplotlib.text import Text

from vtd3.analysis.figures.comparison import fig18_pd_front, pareto_front, pd_front_figure
from vtd3.analysis.pd_search import (
    TRIAL_COLUMNS,
    front_grid,
    front_table,
    mark_table,
    rollout_score,
    search_gains,
    tuning_paths,
    tuning_perception,
    write_gains,
)
from vtd3.config import ConfigError
from vtd3.config.checks import CAR_SPEED_FRACTION
from vtd3.control.pd import Gains, GainsFileError, read_gains
from vtd3.loop.evaluation import make_controller

HAND = Gains(kp=(20.0, 20.0), kd=(2.0, 2.0))
# Toy PD: the error falls as kd grows and is least at kp = (30, 12); the jitter grows with
# kd, so the hand's bound (kd 2 on each axis) makes the constrained optimum kp (30, 12), kd
# (2, 2), error 1.0 (an unconstrained search would push kd to the top of its range).
OPTIMUM = Gains(kp=(30.0, 12.0), kd=(2.0, 2.0))


def toy(g: Gains) -> dict[str, float]:
    return {"Xdif": (math.log(g.kp[0] / 30.0)) ** 2 + 0.5 * (10.0 - g.kd[0]) / 8.0,
            "Ydif": (math.log(g.kp[1] / 12.0)) ** 2 + 0.5 * (10.0 - g.kd[1]) / 8.0,
            "JvX": 0.05 * g.kd[0], "JvY": 0.05 * g.kd[1]}


@pytest.fixture(scope="module")
def toy_search(cfg):
    search = dataclasses.replace(cfg.pd_search, trials=120, seed=2)
    return search_gains(toy, HAND, search)


def test_search_finds_the_toy_optimum_within_the_jitter_bound(toy_search):
    result = toy_search
    assert list(result.trials.columns) == list(TRIAL_COLUMNS)
    assert len(result.trials) == 120
    # The first trial is the hand gains, feasible by definition.
    first = result.trials.iloc[0]
    assert (first["kp_x"], first["kd_y"], bool(first["feasible"])) == (20.0, 2.0, True)
    # Every trial marked feasible meets the bound; the best is one of them.
    feasible = result.trials[result.trials["feasible"]]
    assert (feasible["JvX"] <= 0.1 + 1e-12).all() and (feasible["JvY"] <= 0.1 + 1e-12).all()
    assert result.best_score["JvX"] <= 0.1 + 1e-12 and result.best_score["JvY"] <= 0.1 + 1e-12
    # The hand's error is 1.43; the optimum's 1.0.
    best = result.best_score["Xdif"] + result.best_score["Ydif"]
    assert 1.0 <= best <= 1.05  # within 5 % of the optimum in 120 trials (measured: 1.010)
    assert toy(HAND)["Xdif"] + toy(HAND)["Ydif"] == pytest.approx(1.425, abs=0.001)
    assert result.best.kp[0] == pytest.approx(OPTIMUM.kp[0], rel=0.15)
    assert result.best.kp[1] == pytest.approx(OPTIMUM.kp[1], rel=0.15)
    # kd as high as the bound lets it be (JvX = 0.05 kd <= 0.1), and no higher.
    assert all(1.5 <= kd <= 2.0 for kd in result.best.kd)
    # The bound binds: some trials broke it (with kd above 2) and were not chosen.
    assert (~result.trials["feasible"]).sum() > 0


def test_search_is_deterministic_with_its_seed(cfg, toy_search):
    again = search_gains(toy, HAND, dataclasses.replace(cfg.pd_search, trials=120, seed=2))
    assert again.trials.equals(toy_search.trials)
    other = search_gains(toy, HAND, dataclasses.replace(cfg.pd_search, trials=30, seed=4))
    assert not other.trials.iloc[1:].reset_index(drop=True).equals(
        toy_search.trials.iloc[1:31].reset_index(drop=True))


def test_search_returns_the_hand_gains_when_nothing_beats_them(cfg):
    """A toy where every other gain set is worse or shakier: the hand gains come back."""
    def bowl(g: Gains) -> dict[str, float]:
        off = sum((math.log(a / 20.0)) ** 2 for a in g.kp) + sum((b - 2.0) ** 2 for b in g.kd)
        return {"Xdif": off, "Ydif": 1.0, "JvX": 0.1, "JvY": 0.1}

    result = search_gains(bowl, HAND, dataclasses.replace(cfg.pd_search, trials=15))
    assert result.best == HAND


def test_tuning_paths_are_seeded_new_and_drivable(cfg):
    paths = tuning_paths(cfg)
    assert len(paths) == cfg.pd_search.paths
    assert [p.waypoints for p in paths] == [p.waypoints for p in tuning_paths(cfg)]
    other = tuning_paths(config_with(pd_search={"seed": 1}))
    assert [p.waypoints for p in other] != [p.waypoints for p in paths]
    configured = {t.waypoints for t in cfg.trajectories.values()}
    limit = CAR_SPEED_FRACTION * cfg.sim.max_speed
    for path in paths:
        assert path.waypoints not in configured and not path.walls
        assert path.waypoints[0] == (30.0, 100.0)  # the evaluation's car start
        assert len(path.waypoints) == cfg.pd_search.legs + 1
        legs = np.hypot(*np.diff(np.array(path.waypoints), axis=0).T)
        assert legs.min() >= 40.0 - 1e-9 and legs.max() <= 60.0 + 1e-9
        assert legs.max() / (cfg.vehicle.segment_s - cfg.vehicle.accel_s) < limit
        # Never behind the start, so the drone 40 m behind stays over the ground.
        assert min(y for _, y in path.waypoints) >= 100.0


def test_too_fast_tuning_legs_are_refused_before_any_job():
    with pytest.raises(ConfigError, match="pd_search/leg_length/1"):
        config_with(pd_search={"leg_length": [40.0, 80.0]})


def test_a_search_range_without_the_hand_gains_is_refused():
    with pytest.raises(ConfigError, match="pd_search/kd_range.*hand kd of axis x"):
        config_with(pd_search={"kd_range": [3.0, 10.0]})


def test_projected_tuning_rollout_scores_like_the_rendered_mask_box(cfg):
    """The cheap boxes of the search give the metrics of the rendered ones: the hand PD on the
    first tuning path, within 5 % (measured: Xdif 2.54 against 2.52, JvY 0.160 both), at the
    schema's 640 x 360 frames. In the study's smaller frames the mask box is coarser than the
    projection (at 416 x 234 the oracle's JvY was 12 % higher: 0.177 against 0.158;
    docs/study.md)."""
    short = config_with(camera={"width": 640, "height": 360}, pd_search={"legs": 2})
    path = tuning_paths(short)[:1]
    projected = rollout_score(short, HAND, path, tuning_perception("projected"))
    oracle = rollout_score(short, HAND, path, tuning_perception("oracle"))
    for key in ("Xdif", "Ydif", "JvX", "JvY"):
        assert projected[key] == pytest.approx(oracle[key], rel=0.05), key
    assert projected["Xdif"] < 5.0 and projected["Ydif"] < 15.0  # the PD does follow the car


def test_gains_file_round_trip_and_the_controller_that_reads_it(cfg, toy_search, tmp_path):
    path = tmp_path / "gains.json"
    write_gains(path, toy_search, tuning_paths(cfg), cfg.pd_search)
    assert read_gains(path) == toy_search.best
    saved = json.loads(path.read_text())
    assert saved["hand"] == {"kp": [20.0, 20.0], "kd": [2.0, 2.0]}
    assert saved["trials"] == 120 and set(saved["tuning_paths"]) == {"tuning0", "tuning1"}
    # pd_tuned acts with the file's gains: s1 = 0.1, s2 = 0 from rest gives vx = kp_x * 0.1.
    act = make_controller(cfg, "pd_tuned", {"gains": str(path)})
    assert act((0.1, 0.0))[0] == pytest.approx(0.1 * toy_search.best.kp[0])
    with pytest.raises(ValueError, match="needs inputs\\['gains'\\]"):
        make_controller(cfg, "pd_tuned", {})


@pytest.mark.parametrize(("text", "match"), [
    ("", "not readable JSON"),
    ('{"kp": [20, 20]', "not readable JSON"),
    ("[1, 2]", "holds list"),
    ('{"kp": [20, 20]}', "'kd' must be a pair"),
    ('{"kp": [20], "kd": [2, 2]}', "'kp' must be a pair"),
    ('{"kp": [20, "a"], "kd": [2, 2]}', "'kp' must be a pair"),
    ('{"kp": [20, NaN], "kd": [2, 2]}', "finite and non-negative"),
    ('{"kp": [20, 20], "kd": [-1, 2]}', "finite and non-negative"),
])
def test_a_damaged_gains_file_is_named(cfg, tmp_path, text, match):
    """By read_gains, and so by the pd_tuned rollout job, which reads it through
    make_controller before flying."""
    path = tmp_path / "gains.json"
    path.write_text(text)
    with pytest.raises(GainsFileError, match=match) as err:
        read_gains(path)
    assert str(path) in str(err.value)
    with pytest.raises(GainsFileError, match=match):
        make_controller(cfg, "pd_tuned", {"gains": str(path)})


def test_a_missing_gains_file_is_named(tmp_path):
    with pytest.raises(GainsFileError, match="does not exist"):
        read_gains(tmp_path / "none.json")


def test_front_grid_spans_the_search_ranges(cfg):
    grid = front_grid(config_with(pd_front={"grid": 3}))
    assert len(grid) == 9
    assert [g.kp[0] for g in grid[::3]] == pytest.approx([4.0, math.sqrt(4.0 * 80.0), 80.0])
    assert [g.kd[0] for g in grid[:3]] == pytest.approx([0.0, 5.0, 10.0])
    assert all(g.kp[0] == g.kp[1] and g.kd[0] == g.kd[1] for g in grid)


def test_pareto_front_keeps_only_the_non_dominated_points():
    points = pd.DataFrame({"accuracy": [1.0, 2.0, 3.0, 2.5, 4.0, 1.0],
                           "smoothness": [0.9, 0.5, 0.2, 0.6, 0.2, 1.0]})
    front = pareto_front(points, "accuracy", "smoothness")
    assert front.index.to_list() == [0, 1, 2]  # 3 and 4 and 5 are each beaten by one of them


def test_front_points_and_marks_to_fig18(cfg, tmp_path):
    """Point files -> the grid table (means over trajectories), metrics rows -> the marks, and
    the figure with every grid point, the hand and tuned PD and one dot per TD3 seed."""
    paths = []
    for i, gains in enumerate(front_grid(config_with(pd_front={"grid": 2}))):
        metrics = {t: {"Xdif": 1.0 + i, "Ydif": 2.0, "JvX": 0.1 * (4 - i), "JvY": 0.1}
                   for t in ("square", "sawtooth")}
        metrics["sawtooth"]["Xdif"] += 2.0  # mean Xdif + Ydif over the two: 4 + i
        path = tmp_path / f"point{i}.json"
        path.write_text(json.dumps({**gains.as_dict(), "seed": 0, "metrics": metrics}))
        paths.append(path)
    grid = front_table(paths)
    assert grid["accuracy"].to_list() == pytest.approx([4.0, 5.0, 6.0, 7.0])
    assert grid["smoothness"].to_list() == pytest.approx([0.5, 0.4, 0.3, 0.2])
    assert grid["kp"].to_list() == pytest.approx([4.0, 4.0, 80.0, 80.0])
    rows = [{"trajectory": t, "controller": c, "seed": s, "Xdif": x, "Ydif": 1.0, "JvX": 0.1,
             "JvY": j} for c, s, x, j in [("pd", 0, 3.0, 0.2), ("pd_tuned", 0, 2.0, 0.2),
                                         ("td3", 0, 4.0, 0.5), ("td3", 1, 5.0, 0.3)]
            for t in ("square", "sawtooth")]
    marks = mark_table(pd.DataFrame(rows))
    assert marks[["controller", "seed"]].values.tolist() == [["pd", 0], ["pd_tuned", 0],
                                                              ["td3", 0], ["td3", 1]]
    assert marks["accuracy"].to_list() == pytest.approx([4.0, 3.0, 5.0, 6.0])
    assert marks["smoothness"].to_list() == pytest.approx([0.3, 0.3, 0.6, 0.4])
    fig = pd_front_figure(grid, marks)
    offsets = [c.get_offsets() for c in fig.axes[0].collections]
    assert [len(o) for o in offsets] == [4, 1, 1, 2]  # grid, hand, tuned, the TD3 seeds
    np.testing.assert_allclose(offsets[2], [[3.0, 0.3]])
    fig18_pd_front(grid, marks, tmp_path / "fig18.png", tmp_path / "fig18.pdf")
    assert (tmp_path / "fig18.png").stat().st_size > 10_000
    assert (tmp_path / "fig18.pdf").stat().st_size > 5_000


def test_a_damaged_front_point_is_named(tmp_path):
    path = tmp_path / "point0.json"
    path.write_text('{"kp": [4, 4], "kd": [0, 0]}')
    with pytest.raises(GainsFileError, match=f"point {path}"):
        front_table([path])


def test_fig18_names_clustered_seeds_apart():
    """TD3 seeds within a hair of each other get names that do not overlap, each joined to
    its own dot."""
    grid = pd.DataFrame({"kp": [4.0, 80.0], "kd": [0.0, 10.0], "accuracy": [25.0, 6.0],
                         "smoothness": [0.1, 0.8]})
    marks = pd.DataFrame({"controller": ["pd", "pd_tuned"] + ["td3"] * 4,
                          "seed": [0, 0, 0, 1, 2, 3],
                          "accuracy": [7.45, 7.45, 6.90, 6.91, 6.92, 6.93],
                          "smoothness": [0.308, 0.308, 0.345, 0.346, 0.347, 0.348]})
    fig = pd_front_figure(grid, marks)
    fig.canvas.draw()
    labels = [t for t in fig.axes[0].texts if t.get_text().startswith("seed")]
    assert sorted(t.get_text() for t in labels) == [f"seed {s}" for s in range(4)]
    boxes = [Text.get_window_extent(t) for t in labels]  # the name alone, not its line
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b)
    for t in labels:
        seed = int(t.get_text().split()[1])
        row = marks[(marks.controller == "td3") & (marks.seed == seed)].iloc[0]
        assert t.xy == pytest.approx((row["accuracy"], row["smoothness"]))
