"""PI's own front (analysis/front.py on the pi_front family) and its comparison with PD's
(analysis/pi_vs_pd.py): the family's members in order, pi_front.csv from point files, the
percentages against a hand-made PD front worked out by hand, and the DAG: pi_vs_pd.md builds on
request, outside rule all. Controller pi_tuned: the pick of its gains from the family by hand,
its gains.json and the PI it flies, and the DAG that picks them before its rollouts."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess

import numpy as np
import pandas as pd
import pytest
from conftest import config_with, copy_repo
from test_cluster import SNAKEMAKE, ancestors, parse_dry_run

from vtd3.analysis.front import (
    FRONT_COLUMNS,
    PD_FRONT,
    PI_FRONT,
    front_family,
    front_table,
    read_front_table,
)
from vtd3.analysis.pi_vs_pd import (
    pi_vs_pd_markdown,
    pi_vs_pd_table,
    pick_pi_gains,
    write_pi_gains,
    write_pi_vs_pd,
)
from vtd3.config import PIParams
from vtd3.control.pd import GainsFileError
from vtd3.control.pi import PIController, read_pi_gains
from vtd3.loop.evaluation import make_controller


def test_the_pi_family_is_every_kp_and_ki_kp_major_with_the_configs_pi_among_them(cfg):
    family = front_family(cfg, PI_FRONT)
    assert [(m.kp[0], m.ki[0]) for m in family] == [
        (10.0, 2.0), (10.0, 5.0), (10.0, 15.0), (20.0, 2.0), (20.0, 5.0), (20.0, 15.0),
        (40.0, 2.0), (40.0, 5.0), (40.0, 15.0)]
    assert all(m.kp[0] == m.kp[1] and m.ki[0] == m.ki[1] for m in family)
    assert cfg.pi in family  # kp 20, ki 5: the controller pi flies
    small = front_family(config_with(pi={"lost_target": "hold"},
                                     pi_front={"kp": [8.0, 30.0], "ki": [0.0, 3.0, 9.0]}),
                         PI_FRONT)
    # Member i of kp k, ki j is k * 3 + j: member 4 is kp 30, ki 3.
    assert [(m.kp, m.ki) for m in small[2:5]] == [((8.0, 8.0), (9.0, 9.0)),
                                                  ((30.0, 30.0), (0.0, 0.0)),
                                                  ((30.0, 30.0), (3.0, 3.0))]
    assert all(m.lost_target == "hold" for m in small)


def axis_metrics(xdif, jvx, ydif=1.0, jvy=0.2):
    return {"Xdif": xdif, "JvX": jvx, "JrmsX": 10 * jvx, "Ydif": ydif, "JvY": jvy,
            "JrmsY": 10 * jvy}


def write_pi_point(path, kp, ki, metrics, seed=0):
    path.write_text(json.dumps({"kp": [kp, kp], "ki": [ki, ki], "seed": seed,
                                "metrics": metrics}))
    return path


def write_pd_point(path, kp, metrics, seed=0):
    path.write_text(json.dumps({"kp": [kp, kp], "kd": [2.0, 2.0], "beta": [0.0, 0.0],
                                "seed": seed, "metrics": metrics}))
    return path


# Five PI members, x axis (JvX, Xdif): C (0.05, 7), A (0.15, 4), B (0.3, 3.75), D (0.35, 3.9)
# and E (0.5, 2.5). D is beaten by B (less jitter, less error); the rest make PI's front. On the
# circle the members fly as on the square.
PI_MEMBERS = {"C": (10.0, 2.0, 7.0, 0.05), "A": (20.0, 2.0, 4.0, 0.15),
              "B": (20.0, 5.0, 3.75, 0.3), "D": (20.0, 15.0, 3.9, 0.35),
              "E": (40.0, 5.0, 2.5, 0.5)}


@pytest.fixture
def pi_points(tmp_path):
    return [write_pi_point(tmp_path / f"pi_point{i}.json", kp, ki,
                           {"square": axis_metrics(e, j), "circle": axis_metrics(e, j)})
            for i, (kp, ki, e, j) in enumerate(PI_MEMBERS.values())]


@pytest.fixture
def pd_table(tmp_path):
    """PD's x front on the square, three members: (0.1, 6), (0.2, 4), (0.4, 3); no circle."""
    paths = [write_pd_point(tmp_path / f"pd_point{i}.json", kp, {"square": axis_metrics(e, j)})
             for i, (kp, e, j) in enumerate([(10.0, 6.0, 0.1), (20.0, 4.0, 0.2),
                                             (40.0, 3.0, 0.4)])]
    return front_table(paths)


def test_pi_front_csv_has_kp_and_ki_for_kd_and_beta_and_marks_pis_front(pi_points, tmp_path):
    table = front_table(pi_points)
    assert list(table.columns) == ["point", "kp", "ki", "seed", "trajectory", "axis", "error",
                                   "jitter", "jerk", "on_front"]
    assert list(table.columns) == list(PI_FRONT.columns)
    assert len(table) == 5 * 2 * 2  # members x trajectories x axes
    x = table[(table["axis"] == "x") & (table["trajectory"] == "square")]
    assert x["point"].tolist() == [0, 1, 2, 3, 4]
    assert x["kp"].tolist() == [10.0, 20.0, 20.0, 20.0, 40.0]
    assert x["ki"].tolist() == [2.0, 2.0, 5.0, 15.0, 5.0]
    assert x["jerk"].tolist() == pytest.approx([0.5, 1.5, 3.0, 3.5, 5.0])
    assert x["on_front"].tolist() == [True, True, True, False, True]  # D beaten by B
    # y: every member at (0.2, 1.0), the first of equals kept.
    y = table[(table["axis"] == "y") & (table["trajectory"] == "square")]
    assert y["on_front"].tolist() == [True, False, False, False, False]
    path = tmp_path / "pi_front.csv"
    table.to_csv(path, index=False)
    pd.testing.assert_frame_equal(read_front_table(path, PI_FRONT), table)
    # PD's reader wants PD's columns, and says which are missing.
    with pytest.raises(GainsFileError, match="pd_front table .* lacks the column.s. kd, beta"):
        read_front_table(path)
    assert list(PD_FRONT.columns) == list(FRONT_COLUMNS)


def test_points_of_two_families_or_of_none_are_refused(pi_points, tmp_path):
    pd_point = write_pd_point(tmp_path / "pd.json", 20.0, {"square": axis_metrics(4.0, 0.2)})
    with pytest.raises(GainsFileError, match="are of 2 families, not one"):
        front_table([pi_points[0], pd_point])
    odd = tmp_path / "odd.json"
    odd.write_text(json.dumps({"kp": [1, 1], "kd": [1, 1], "ki": [1, 1], "seed": 0,
                               "metrics": {"square": axis_metrics(1, 1)}}))
    with pytest.raises(GainsFileError, match=re.escape(f"front point {odd} names the gains "
                                                       "kd, ki, kp, those of no family")):
        front_table([odd])


def test_each_pi_member_on_its_front_against_pds_front_by_hand(pd_table, pi_points, tmp_path):
    pi_table = front_table(pi_points)
    table = pi_vs_pd_table(pd_table, pi_table)
    x = table[(table["axis"] == "x") & (table["trajectory"] == "square")].set_index("point")
    # PI's front from the smoothest, D (point 3) left out: C, A, B, E.
    assert x.index.tolist() == [0, 1, 2, 4]
    assert x["error_metric"].unique().tolist() == ["Xdif"]
    # A (0.15, 4.0): PD's front at jitter 0.15 is halfway from 6 to 4, 5.0 m, so A tracks
    # 100 (5 - 4) / 5 = 20 % closer; PD reaches 4.0 m at jitter 0.2, so A jitters
    # 100 (0.2 - 0.15) / 0.2 = 25 % less.
    a = x.loc[1]
    assert (a["kp"], a["ki"]) == (20.0, 2.0)
    assert a["pd_error_at_jitter"] == pytest.approx(5.0)
    assert a["accuracy_pct"] == pytest.approx(20.0)
    assert a["pd_jitter_at_error"] == pytest.approx(0.2)
    assert a["smoothness_pct"] == pytest.approx(25.0)
    # B (0.3, 3.75): PD's error at 0.3 is halfway from 4 to 3, 3.5 m: B is
    # 100 (3.5 - 3.75) / 3.5 = -7.14 % behind; PD reaches 3.75 m a quarter of the way from
    # (0.2, 4) to (0.4, 3), at 0.25: B jitters 100 (0.25 - 0.3) / 0.25 = -20 % more.
    b = x.loc[2]
    assert b["pd_error_at_jitter"] == pytest.approx(3.5)
    assert b["accuracy_pct"] == pytest.approx(-100 * 0.25 / 3.5)
    assert b["pd_jitter_at_error"] == pytest.approx(0.25)
    assert b["smoothness_pct"] == pytest.approx(-20.0)
    # C (0.05, 7.0): smoother than every PD, so no PD error to compare; worse than PD's softest
    # (6 m), where PD's least jitter 0.1 stands: 100 (0.1 - 0.05) / 0.1 = 50 % smoother.
    c = x.loc[0]
    assert math.isnan(c["pd_error_at_jitter"]) and math.isnan(c["accuracy_pct"])
    assert c["accuracy_note"] == "smoother than every PD, whose least jitter is 0.1"
    assert c["smoothness_pct"] == pytest.approx(50.0)
    # E (0.5, 2.5): shakier than PD's stiffest, where its least error 3 m stands:
    # 100 (3 - 2.5) / 3 = 16.7 % closer; closer than every PD, so no PD jitter to compare.
    e = x.loc[4]
    assert e["accuracy_pct"] == pytest.approx(100 * 0.5 / 3)
    assert math.isnan(e["smoothness_pct"])
    assert e["smoothness_note"] == "closer than every PD, whose least error is 3"
    # PD flew no circle: every number there undefined, and said so.
    circle = table[table["trajectory"] == "circle"]
    assert len(circle) == 4 + 1  # x: C, A, B, E; y: the first member
    assert circle["accuracy_pct"].isna().all() and circle["smoothness_pct"].isna().all()
    assert set(circle["accuracy_note"]) == {"no PD front on this trajectory"}
    # x before y, the trajectories in PI's table's order.
    assert list(dict.fromkeys(zip(table["axis"], table["trajectory"], strict=True))) == [
        ("x", "square"), ("x", "circle"), ("y", "square"), ("y", "circle")]

    md = pi_vs_pd_markdown(table)
    assert "One seed (the fronts', seed 0), so no interval." in md
    assert "| square | 20 | 2 | 4 | 5 | +20.0 % | 0.15 | 0.2 | +25.0 % |" in md
    assert ("| square | 10 | 2 | 7 | - | undefined (smoother than every PD, whose least jitter is "
            "0.1) | 0.05 | 0.1 | +50.0 % |") in md
    assert "**x axis: Xdif against JvX**" in md and "**y axis: Ydif against JvY**" in md
    write_pi_vs_pd(pd_table, pi_table, tmp_path / "p.csv", tmp_path / "p.md")
    assert (tmp_path / "p.md").read_text() == md
    assert len(pd.read_csv(tmp_path / "p.csv")) == len(table)


def test_fronts_flown_at_different_seeds_are_not_compared(pd_table, tmp_path):
    point = write_pi_point(tmp_path / "p.json", 20.0, 5.0, {"square": axis_metrics(4.0, 0.2)},
                           seed=1)
    with pytest.raises(ValueError, match=r"seeds \[0, 1\], not at one"):
        pi_vs_pd_table(pd_table, front_table([point]))
    with pytest.raises(ValueError, match=r"seeds \[0, 1\], not at one"):
        pick_pi_gains(pd_table, front_table([point]))


# ----------------------------------------------------------------------------- pi_tuned

# PD's front, the same on the square and the circle: x (JvX, Xdif) (0.1, 6), (0.2, 4), (0.4, 3);
# y (JvY, Ydif) (0.1, 2), (0.2, 1), (0.4, 0.8).
PD_BOTH_AXES = [(10.0, (6.0, 0.1, 2.0, 0.1)), (20.0, (4.0, 0.2, 1.0, 0.2)),
                (40.0, (3.0, 0.4, 0.8, 0.4))]
# Three PI members, (Xdif, JvX, Ydif, JvY) on the square and on the circle.
PI_FAMILY = [
    (10.0, 2.0, {"square": (4.0, 0.15, 1.5, 0.15), "circle": (3.6, 0.2, 1.35, 0.15)}),
    (20.0, 2.0, {"square": (1.8, 0.4, 0.8, 0.2), "circle": (2.0, 0.05, 1.0, 0.2)}),
    (40.0, 5.0, {"square": (3.15, 0.3, 0.855, 0.3), "circle": (2.7, 0.5, 0.48, 0.4)}),
]


@pytest.fixture
def family_tables(tmp_path):
    pd_points = [write_pd_point(tmp_path / f"pd{i}.json", kp,
                                {t: axis_metrics(*m) for t in ("square", "circle")})
                 for i, (kp, m) in enumerate(PD_BOTH_AXES)]
    pi_points = [write_pi_point(tmp_path / f"pi{i}.json", kp, ki,
                                {t: axis_metrics(*m) for t, m in metrics.items()})
                 for i, (kp, ki, metrics) in enumerate(PI_FAMILY)]
    return front_table(pd_points), front_table(pi_points)


def test_pi_tuned_picks_each_axis_best_mean_accuracy_among_members_defined_everywhere(
        family_tables):
    """Accuracy at equal smoothness, 100 (F_E(J) - E) / F_E(J), by hand.
    x: member 0 at 0.15 on the square, F = 5 (halfway from 6 to 4): +20 %; at 0.2 on the circle,
    F = 4: +10 %; mean +15. Member 1 at 0.4 on the square, F = 3: +40 %, the best there, but at
    0.05 on the circle it is smoother than every PD: undefined, so not eligible. Member 2 at 0.3
    on the square, F = 3.5: +10 %; at 0.5 on the circle, F = 3: +10 %; mean +10.
    y: member 0 at 0.15, F = 1.5: 0 % and +10 %, mean +5; member 1 at 0.2, F = 1: +20 % and 0 %,
    mean +10; member 2 at 0.3 on the square, F = 0.9: +5 %; at 0.4 on the circle, F = 0.8:
    +40 %; mean +22.5, though member 1 beats it on the square (less jitter, less error)."""
    pd_table, pi_table = family_tables
    off_front = pi_table[(pi_table["point"] == 2) & (pi_table["trajectory"] == "square")
                         & (pi_table["axis"] == "y")]
    assert not off_front["on_front"].item()  # picked all the same: every member is read
    pick = pick_pi_gains(pd_table, pi_table)
    x, y = pick.axes["x"], pick.axes["y"]
    assert (x.point, x.kp, x.ki) == (0, 10.0, 2.0)
    assert x.accuracy_pct == pytest.approx(15.0)
    assert (y.point, y.kp, y.ki) == (2, 40.0, 5.0)
    assert y.accuracy_pct == pytest.approx(22.5)
    assert pick.kp == (10.0, 40.0) and pick.ki == (2.0, 5.0) and pick.seed == 0
    # Without the circle, member 1's +40 % on the square is defined and best in x.
    square = pick_pi_gains(pd_table, pi_table[pi_table["trajectory"] == "square"])
    assert square.axes["x"].point == 1
    assert square.axes["x"].accuracy_pct == pytest.approx(40.0)


def test_pi_tuned_has_no_gains_on_an_axis_where_no_member_is_defined_everywhere(pd_table,
                                                                                 tmp_path):
    """PD's y front on the square is the one point (0.2, 1.0); every PI member jitters 0.1 in y,
    smoother than every PD, while in x each has PD's front to be read against."""
    points = [write_pi_point(tmp_path / f"pi{i}.json", kp, 2.0,
                             {"square": axis_metrics(4.0, 0.2, 1.0, 0.1)})
              for i, kp in enumerate((10.0, 20.0))]
    with pytest.raises(ValueError, match="on the y axis: pi_tuned has no gains"):
        pick_pi_gains(pd_table, front_table(points))


def test_pi_tuned_gains_json_round_trip_and_damaged_files(family_tables, tmp_path):
    pick = pick_pi_gains(*family_tables)
    path = tmp_path / "pi_tuned" / "gains.json"
    write_pi_gains(path, pick)
    data = json.loads(path.read_text())
    assert (data["kp"], data["ki"]) == ([10.0, 40.0], [2.0, 5.0])
    assert data["x"]["point"] == 0 and data["x"]["accuracy_pct"] == pytest.approx(15.0)
    assert data["y"]["point"] == 2 and data["y"]["accuracy_pct"] == pytest.approx(22.5)
    assert not list(path.parent.glob(".*"))  # no temporary file left beside it
    base = PIParams(kp=(20.0, 20.0), ki=(5.0, 5.0), lost_target="hold")
    assert read_pi_gains(path, base) == PIParams(kp=(10.0, 40.0), ki=(2.0, 5.0),
                                                 lost_target="hold")

    missing = tmp_path / "none.json"
    with pytest.raises(GainsFileError, match=re.escape(f"gains file {missing} does not exist")):
        read_pi_gains(missing, base)
    damaged = tmp_path / "damaged.json"
    damaged.write_text('{"kp": [10, 40], "ki": [2,')
    with pytest.raises(GainsFileError, match=re.escape(f"gains file {damaged} is not readable")):
        read_pi_gains(damaged, base)
    for body, error in (('{"kp": [10, 40], "ki": [2, -5]}', "'ki' must be finite and non-neg"),
                        ('{"kp": [10, 40], "kd": [2, 5]}', "'ki' must be a pair of numbers"),
                        ('[10, 40]', "holds list, not an object")):
        damaged.write_text(body)
        with pytest.raises(GainsFileError, match=re.escape(f"gains file {damaged}")
                           + ".*" + re.escape(error)):
            read_pi_gains(damaged, base)


def test_make_controller_pi_tuned_flies_the_gains_files_pi(tmp_path):
    cfg = config_with(pi={"lost_target": "hold"})
    gains = tmp_path / "gains.json"
    gains.write_text('{"kp": [10, 40], "ki": [2, 5]}')
    act = make_controller(cfg, "pi_tuned", {"gains": str(gains)})
    by_hand = PIController(PIParams(kp=(10.0, 40.0), ki=(2.0, 5.0), lost_target="hold"),
                           cfg.sim.control_period_s, cfg.sim.max_speed)
    states = [(0.1, -0.1), (0.2, -0.1), None, (0.05, 0.02), (0.1, 0.0)]
    flown = np.array([act(s) for s in states])
    np.testing.assert_allclose(flown, [by_hand.act(s) for s in states], atol=1e-12)
    # ki s T with T 0.3 s: 2 x 0.1 x 0.3 and 5 x 0.1 x 0.3; then kp on the change, 10 x 0.1 in
    # x; then the car lost, the command held.
    np.testing.assert_allclose(flown[:3], [[0.06, 0.15], [1.18, 0.3], [1.18, 0.3]], atol=1e-12)
    pi = make_controller(cfg, "pi", {})  # the config's kp 20, ki 5: another flight
    assert not np.allclose([pi(s) for s in states], flown)
    with pytest.raises(ValueError, match=r"'pi_tuned' needs inputs\['gains'\].*rule tune_pi"):
        make_controller(cfg, "pi_tuned", {})


def test_pi_tuned_rollouts_wait_for_the_gains_picked_from_pis_front(tmp_path, cfg):
    repo = copy_repo(tmp_path)
    overlay = tmp_path / "pi_tuned.yaml"
    overlay.write_text("controllers: [pd, pi_tuned]\n")
    jobs = dry_run(repo, "--configfile", "config/config.yaml", str(overlay))
    [tune] = [j for j in jobs if j.rule == "tune_pi"]
    assert tune.inputs == ["results/tables/front.csv", "results/tables/pi_front.csv"]
    assert "results/controller/pi_tuned/gains.json" in tune.outputs
    index = {id(j): i for i, j in enumerate(jobs)}
    before = ancestors(jobs)
    points = {index[id(j)] for j in jobs if j.rule == "pi_front_point"}
    assert len(points) == len(cfg.pi_front.kp) * len(cfg.pi_front.ki) == 9
    [pi_front] = [index[id(j)] for j in jobs if j.rule == "pi_front"]
    tuned = [j for j in jobs if j.rule == "rollout" and j.wildcards["controller"] == "pi_tuned"]
    assert len(tuned) == len(cfg.evaluate + cfg.heldout) * len(cfg.seeds)
    for rollout in tuned:
        assert "results/controller/pi_tuned/gains.json" in rollout.inputs
        assert {index[id(tune)], pi_front, *points} <= before[index[id(rollout)]]
    pd_rollouts = [j for j in jobs if j.rule == "rollout" and j.wildcards["controller"] == "pd"]
    assert pd_rollouts and not any(index[id(tune)] in before[index[id(j)]] for j in pd_rollouts)
    # The report's cost table lists the pick and PI's front with the rest of the run.
    [report] = [j for j in jobs if j.rule == "report"]
    assert {"results/benchmarks/tune_pi/tune_pi.tsv",
            "results/benchmarks/pi_front/front.tsv"} <= set(report.inputs)


def dry_run(repo, *args):
    proc = subprocess.run([SNAKEMAKE, *args, "-n", "--cores", "2"], cwd=repo,
                          env={**os.environ, "PYTHONPATH": str(repo / "src")},
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return parse_dry_run(proc.stdout + proc.stderr)


def test_pi_vs_pd_builds_on_request_and_rule_all_flies_no_pi(tmp_path, cfg):
    repo = copy_repo(tmp_path)
    assert not ({"pi_front_point", "pi_front", "pi_vs_pd", "tune_pi"}
                & {j.rule for j in dry_run(repo)})
    jobs = dry_run(repo, "results/tables/pi_vs_pd.md")
    points = sorted((j for j in jobs if j.rule == "pi_front_point"),
                    key=lambda j: int(j.wildcards["point"]))
    assert [j.outputs for j in points] == [[f"results/pi_front/point{i}.json"]
                                           for i in range(len(cfg.pi_front.kp)
                                                          * len(cfg.pi_front.ki))]
    assert all(j.wildcards["family"] == "pi_front" for j in points)
    [table] = [j for j in jobs if j.rule == "pi_front"]
    assert table.outputs == ["results/tables/pi_front.csv"]
    assert len(table.inputs) == len(points) == 9
    [comparison] = [j for j in jobs if j.rule == "pi_vs_pd"]
    assert comparison.inputs == ["results/tables/front.csv", "results/tables/pi_front.csv"]
    # PD's front as rule all builds it, no more.
    assert len([j for j in jobs if j.rule == "pd_front_point"]) == len(front_family(cfg))
