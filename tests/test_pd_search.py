"""The PD gain search (analysis/pd_search.py): the optimiser on a toy objective with a known
constrained optimum, determinism, the tuning paths, the gains file and the pd_tuned controller
that reads it."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from conftest import config_with

from vtd3.analysis.pd_search import (
    TRIAL_COLUMNS,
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
