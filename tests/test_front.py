"""PD's front on each axis (analysis/front.py), the matched comparison against it
(analysis/matched.py) and Fig. 18 (analysis/figures/front.py): the families (PD's and a PI's),
the envelope and its interpolation, by hand and on PDs flown in the loop, the matched numbers
with the front moved by seed, and the figure's marks."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from conftest import config_with

from vtd3.analysis.figures.front import fig18_pd_front, front_figure
from vtd3.analysis.front import (
    FRONT_COLUMNS,
    Front,
    fly_point,
    front_family,
    front_table,
    fronts,
    on_front,
    read_front_table,
)
from vtd3.analysis.intervals import Bootstrap
from vtd3.analysis.matched import front_pairs, matched_markdown, matched_table, write_matched
from vtd3.control.pd import GainsFileError
from vtd3.loop.evaluation import make_perception

BOOT = Bootstrap(resamples=999, confidence=0.95, seed=0)


def test_the_family_is_every_combination_with_the_hand_pd_among_the_defaults(cfg):
    family = front_family(cfg)
    assert len(family) == len(cfg.pd_front.kp) * len(cfg.pd_front.kd) * len(cfg.pd_front.beta)
    assert cfg.pd in family  # the hand gains, unfiltered
    small = front_family(config_with(pd_front={"kp": [10.0, 40.0], "kd": [1.0, 3.0],
                                               "beta": [0.0, 0.5]}))
    assert [(m.kp[0], m.kd[0], m.beta[0]) for m in small[:3]] == [(10.0, 1.0, 0.0),
                                                                   (10.0, 1.0, 0.5),
                                                                   (10.0, 3.0, 0.0)]
    assert all(m.kp[0] == m.kp[1] and m.beta[0] == m.beta[1] for m in small)
    assert all(m.lost_target == cfg.pd.lost_target for m in small)


def test_the_envelope_keeps_the_points_no_smoother_point_beats():
    error = np.array([5.0, 4.0, 4.5, 3.0, 3.5, 3.0, 6.0])
    jitter = np.array([0.1, 0.2, 0.25, 0.3, 0.1, 0.4, 0.05])
    # 4 (3.5 at 0.1) beats 0 (5.0 at 0.1); 2 is beaten by 1, 5 by 3 (same error, more jitter).
    assert on_front(error, jitter).tolist() == [False, False, False, True, True, False, True]


def test_the_front_interpolates_holds_its_far_ends_and_refuses_its_unknown_sides():
    front = Front(jitter=np.array([0.1, 0.2, 0.4]), error=np.array([6.0, 4.0, 3.0]),
                  jerk=np.array([1.0, 2.0, 6.0]))
    assert front.error_at(0.15) == pytest.approx(5.0)
    assert front.error_at(0.3) == pytest.approx(3.5)
    assert front.jitter_at(5.0) == pytest.approx(0.15)
    assert front.jitter_at(3.5) == pytest.approx(0.3)
    assert front.jerk_at(3.5) == pytest.approx(4.0)
    # Shakier than the stiffest member: every member qualifies, the least error stands.
    assert front.error_at(0.8) == pytest.approx(3.0)
    # Worse than the softest member: its jitter and jerk stand.
    assert front.jitter_at(9.0) == pytest.approx(0.1) and front.jerk_at(9.0) == pytest.approx(1.0)
    # Smoother, or closer, than every member: unknown.
    assert np.isnan(front.error_at(0.05)) and np.isnan(front.jitter_at(2.9))
    assert np.isnan(front.jerk_at(2.9))


def write_point(path, kp, beta, metrics, seed=0):
    path.write_text(json.dumps({"kp": [kp, kp], "kd": [2.0, 2.0], "beta": [beta, beta],
                                "seed": seed, "metrics": metrics}))
    return path


def axis_metrics(xdif, jvx, ydif, jvy):
    return {"Xdif": xdif, "JvX": jvx, "JrmsX": 10 * jvx, "Ydif": ydif, "JvY": jvy,
            "JrmsY": 10 * jvy}


@pytest.fixture
def front_csv(tmp_path):
    """Three members on one trajectory: the x front runs (0.1, 6) (0.2, 4) (0.4, 3); the y front
    is the first two members, the third beaten by the second."""
    members = [(10.0, 0.0, axis_metrics(6.0, 0.1, 2.0, 0.2)),
               (20.0, 0.0, axis_metrics(4.0, 0.2, 1.5, 0.3)),
               (40.0, 0.5, axis_metrics(3.0, 0.4, 1.8, 0.35))]
    paths = [write_point(tmp_path / f"point{i}.json", kp, beta, {"square": m})
             for i, (kp, beta, m) in enumerate(members)]
    table = front_table(paths)
    path = tmp_path / "front.csv"
    table.to_csv(path, index=False)
    return path


def test_front_table_has_a_row_per_member_trajectory_and_axis(front_csv):
    table = read_front_table(front_csv)
    assert list(table.columns) == list(FRONT_COLUMNS)
    x = table[table["axis"] == "x"]
    assert x["error"].tolist() == [6.0, 4.0, 3.0]
    assert x["jerk"].tolist() == pytest.approx([1.0, 2.0, 4.0])
    assert x["on_front"].tolist() == [True, True, True]
    assert table[table["axis"] == "y"]["on_front"].tolist() == [True, True, False]
    assert table["beta"].tolist() == [0.0, 0.0, 0.0, 0.0, 0.5, 0.5]
    front = fronts(table)[("square", "y")]
    assert front.jitter.tolist() == [0.2, 0.3] and front.error.tolist() == [2.0, 1.5]


def test_a_damaged_point_is_named(tmp_path):
    path = tmp_path / "point0.json"
    path.write_text('{"kp": [4, 4], "kd": [0, 0], "beta": [0, 0], "seed": 0}')
    with pytest.raises(GainsFileError, match=f"front point {path}"):
        front_table([path])
    write_point(path, 4.0, 1.5, {"square": axis_metrics(1, 1, 1, 1)})
    with pytest.raises(GainsFileError, match="'beta' must be a pair in"):
        front_table([path])


def runs(controller, seeds, values):
    """metrics.csv rows of one controller on the square: values[i] = (Xdif, JvX, Ydif, JvY)."""
    return [{"trajectory": "square", "controller": controller, "seed": s, "Xdif": v[0],
             "JvX": v[1], "Ydif": v[2], "JvY": v[3], "JrmsX": 10 * v[1], "JrmsY": 10 * v[3]}
            for s, v in zip(seeds, values, strict=True)]


def test_matched_numbers_with_the_front_moved_by_the_hand_pds_seeds(front_csv):
    front = read_front_table(front_csv)
    # The hand PD: on the x front at seed 0, then 0.5 m worse at seed 1 and 0.02 m/s shakier
    # at seed 2; TD3: at the front's jitter 0.15 with 4.5 m (front: 5.0) on seed 0, and the same
    # offsets as PD's on seeds 1 and 2, so on every seed 0.5 m closer than the front moved.
    metrics = pd.DataFrame(
        runs("pd", [0, 1, 2], [(4.0, 0.2, 1.5, 0.3), (4.5, 0.2, 1.5, 0.3),
                               (4.0, 0.22, 1.5, 0.3)])
        + runs("td3", [0, 1, 2], [(4.5, 0.15, 1.5, 0.3), (5.0, 0.15, 1.5, 0.3),
                                  (4.5, 0.17, 1.5, 0.3)]))
    matched = matched_table(front, metrics, BOOT)
    x = matched[(matched["controller"] == "td3") & (matched["axis"] == "x")].iloc[0]
    # The front at TD3's jitter, per seed: 5.0, 5.0 + 0.5, 5.0 (seed 2's jitter shift undone).
    assert x["front_error_at_jitter"] == pytest.approx((5.0 + 5.5 + 5.0) / 3)
    assert x["accuracy_pct"] == pytest.approx(100 * (15.5 / 3 - 14.0 / 3) / (15.5 / 3))
    assert x["accuracy_low"] <= x["accuracy_pct"] <= x["accuracy_high"]
    assert x["front_seed_shift"] == "hand PD"
    # The front's jitter at TD3's errors 4.5, 5.0 - 0.5 and 4.5: 0.175, 0.175, 0.175 + 0.02.
    assert x["front_jitter_at_error"] == pytest.approx((0.175 + 0.175 + 0.195) / 3)
    assert x["smoothness_pct"] == pytest.approx(100 * (0.545 - 0.47) / 0.545)
    # The same per-seed values as the claims check's baseline "front", the jerk beside them:
    # the front's JrmsX at TD3's error 4.5 is 1.75 (between 1 at 6 m and 2 at 4 m), moved by
    # the hand PD's 0.2 on seed 2.
    pairs = front_pairs(front, metrics, "td3")
    np.testing.assert_allclose(pairs[("Xdif", "square")].baseline, [5.0, 5.5, 5.0])
    np.testing.assert_allclose(pairs[("Xdif", "square")].candidate, [4.5, 5.0, 4.5])
    np.testing.assert_allclose(pairs[("JrmsX", "square")].baseline, [1.75, 1.75, 1.95])
    assert ("Zdif", "square") not in pairs  # no axis of the front
    # y: TD3 sits on the hand PD, a point of the front: 0 % on both.
    y = matched[(matched["controller"] == "td3") & (matched["axis"] == "y")].iloc[0]
    assert y["accuracy_pct"] == pytest.approx(0.0, abs=1e-9)
    assert y["smoothness_pct"] == pytest.approx(0.0, abs=1e-9)


def test_a_pi_is_matched_against_the_front_and_the_pds_are_not(front_csv):
    """pi and pi_tuned get matched.csv rows as the TD3s do (after them, in metrics.csv's
    order); pd and pd_tuned, the front's own family, get none."""
    metrics = pd.DataFrame(
        runs("pi_tuned", [0, 1], [(4.5, 0.15, 1.5, 0.3), (4.5, 0.15, 1.5, 0.3)])
        + runs("pd_tuned", [0, 1], [(4.0, 0.2, 1.5, 0.3), (4.0, 0.2, 1.5, 0.3)])
        + runs("td3", [0, 1], [(5.5, 0.15, 1.5, 0.3), (5.5, 0.15, 1.5, 0.3)]))
    matched = matched_table(read_front_table(front_csv), metrics, BOOT)
    assert matched["controller"].tolist() == ["pi_tuned", "pi_tuned", "td3", "td3"]
    x = matched[matched["axis"] == "x"].set_index("controller")
    # At jitter 0.15 the front's error is 5.0: the PI 0.5 m closer, the TD3 0.5 m behind.
    assert x.loc["pi_tuned", "accuracy_pct"] == pytest.approx(10.0)
    assert x.loc["td3", "accuracy_pct"] == pytest.approx(-10.0)


def test_a_td3_seed_smoother_or_closer_than_every_member_is_undefined_and_named(front_csv,
                                                                                 tmp_path):
    metrics = pd.DataFrame(runs("td3", [0, 1], [(2.0, 0.05, 1.5, 0.3), (4.0, 0.2, 1.5, 0.3)]))
    matched = matched_table(read_front_table(front_csv), metrics, BOOT)
    x = matched[matched["axis"] == "x"].iloc[0]
    assert x["front_seed_shift"] == "none"  # no hand PD ran
    assert math.isnan(x["accuracy_pct"]) and math.isnan(x["smoothness_pct"])
    assert "seed 0 (0.05)" in x["accuracy_note"] and "least jitter 0.1" in x["accuracy_note"]
    assert "seed 1" not in x["accuracy_note"]
    assert "seed 0 (2)" in x["smoothness_note"] and "least error 3" in x["smoothness_note"]
    md = matched_markdown(matched, BOOT)
    assert "undefined (below the front's least jitter 0.1: seed 0 (0.05))" in md
    write_matched(read_front_table(front_csv), metrics, BOOT, tmp_path / "m.csv",
                  tmp_path / "m.md")
    assert pd.read_csv(tmp_path / "m.csv").shape[0] == 2
    assert (tmp_path / "m.md").read_text() == md


def test_a_td3_behind_the_fronts_far_ends_is_measured_against_them(front_csv):
    """Shakier than the stiffest member and worse than the softest, as the paper's TD3 flies:
    the front's least error (3 m) and least jitter (0.1 m/s) stand against it."""
    metrics = pd.DataFrame(runs("td3", [0, 1], [(9.0, 0.8, 1.5, 0.3), (7.0, 0.6, 1.5, 0.3)]))
    x = matched_table(read_front_table(front_csv), metrics, BOOT).iloc[0]
    assert x["axis"] == "x"
    assert x["front_error_at_jitter"] == pytest.approx(3.0)
    assert x["accuracy_pct"] == pytest.approx(100 * (3.0 - 8.0) / 3.0)
    assert x["front_jitter_at_error"] == pytest.approx(0.1)
    assert x["smoothness_pct"] == pytest.approx(100 * (0.1 - 0.7) / 0.1)
    assert x["accuracy_note"] == "" or pd.isna(x["accuracy_note"])


def test_the_front_flown_in_the_loop_predicts_a_pd_between_two_of_its_gains():
    """PD flown with kp 8 and 32 (with mask boxes, on one diagonal leg) makes a two-point x
    front; PD with kp 16, flown apart, lies where the front says at its jitter."""
    cfg = config_with(camera={"width": 320, "height": 180},
                      trajectories={"leg": {"waypoints": [[30, 100], [60, 150]]}},
                      evaluate=["leg"], heldout=[],
                      pd_front={"kp": [8.0, 16.0, 32.0], "beta": [0.0]})
    perception = make_perception(cfg, "oracle", {})
    grid, middle = [], None
    for member in front_family(cfg):
        point = fly_point(cfg, member, ["leg"], perception, seed=0)
        if member.kp[0] == 16.0:
            middle = point["metrics"]["leg"]
        else:
            grid.append(point)
    table = pd.DataFrame([{"point": i, "kp": p["kp"][0], "kd": 2.0, "beta": 0.0, "seed": 0,
                           "trajectory": "leg", "axis": "x", "error": p["metrics"]["leg"]["Xdif"],
                           "jitter": p["metrics"]["leg"]["JvX"], "jerk": 0.0, "on_front": True}
                          for i, p in enumerate(grid)])
    stiff, soft = grid[1]["metrics"]["leg"], grid[0]["metrics"]["leg"]
    assert stiff["Xdif"] < middle["Xdif"] < soft["Xdif"]  # a stiffer PD tracks closer ...
    assert soft["JvX"] < middle["JvX"] < stiff["JvX"]  # ... and jitters more
    predicted = float(fronts(table)[("leg", "x")].error_at(middle["JvX"]))
    assert predicted == pytest.approx(middle["Xdif"], rel=0.05)


def test_fig18_marks_the_front_the_hand_pd_and_each_td3_seed(front_csv, tmp_path):
    front = read_front_table(front_csv)
    metrics = pd.DataFrame(runs("pd", [0, 1], [(4.0, 0.2, 1.5, 0.3)] * 2)
                           + runs("td3", [0, 1], [(4.5, 0.15, 1.4, 0.31), (4.4, 0.16, 1.3, 0.3)])
                           + runs("td3_paper", [0, 1], [(9.0, 0.5, 3.0, 0.6)] * 2))
    fig = front_figure(front, metrics)
    by_gid = {a.get_gid(): a for ax in fig.axes for a in (*ax.lines, *ax.collections)}
    line = by_gid["front/y/square"]
    assert line.get_xdata().tolist() == [0.2, 0.3] and line.get_ydata().tolist() == [2.0, 1.5]
    # Held at its ends: the y front's least error (1.5) right of its stiffest point (0.3), its
    # least jitter (0.2) above its softest point (2.0 m).
    held = by_gid["front_held/stiff/y/square"]
    assert held.get_xdata()[0] == 0.3 and held.get_ydata().tolist() == [1.5, 1.5]
    up = by_gid["front_held/soft/y/square"]
    assert up.get_xdata().tolist() == [0.2, 0.2] and up.get_ydata()[0] == 2.0
    assert up.get_ydata()[1] > 3.0  # to the panel's top, above the paper's TD3 at 3 m
    np.testing.assert_allclose(by_gid["td3/x/square"].get_offsets(), [[0.15, 4.5], [0.16, 4.4]])
    np.testing.assert_allclose(by_gid["td3_paper/y/square"].get_offsets(), [[0.6, 3.0]] * 2)
    assert len(by_gid["pd/x/square"].get_offsets()) == 2
    fig18_pd_front(front, metrics, tmp_path / "fig18.png", tmp_path / "fig18.pdf")
    assert (tmp_path / "fig18.png").stat().st_size > 10_000
