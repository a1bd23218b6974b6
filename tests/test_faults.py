"""Truncated or corrupt outputs of a finished job are refused by the job that reads them, with the
file named (issue 14).

Jobs write through a temporary sibling renamed when complete (`jobs.atomic_path`), so Snakemake
never takes a half-written file for an output. These tests cover the rest: a file damaged after
its job finished (a full disk, a bad copy, an editor), read by the next job. Each file type has one
reader where it is read, and each damage below must raise that reader's error with the path and
what is wrong in the message, never give numbers or a figure from the part that is left:

    rollout CSV      metrics.read_rollout_log        (metrics job)
    metrics json     tables.read_metrics             (tables job)
    model.zip        control.td3.load_model          (rollouts, Fig. 17)
    training.csv     control.plots.read_training_log (Fig. 10, report)
    box_noise.json   perception.box_noise.load_box_noise (TD3 training, report)

The damaged files come from real outputs: a short PD rollout, its metrics json, a 40-step TD3
training on the fast path and a fitted box-noise model's json.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import pytest
from conftest import EXACT_BOXES_CAPS_SIGMA, config_with

from vtd3.analysis.figures.training import TrainingLogError, read_training_log
from vtd3.analysis.metrics import (
    RolloutLogError,
    command_diagnostics,
    read_rollout_log,
    rollout_rows,
    tracking_metrics,
)
from vtd3.analysis.tables import MetricsFileError, Run, read_metrics
from vtd3.config import Config
from vtd3.control.td3 import ModelFileError, TD3Controller, load_model, residual_base
from vtd3.jobs import write_json
from vtd3.loop.evaluation import make_controller, make_perception
from vtd3.loop.rollout import run_rollout
from vtd3.perception.box_noise import BoxNoise, BoxNoiseError, ErrorModel, load_box_noise
from vtd3.rl.training import train_td3
from vtd3.sim.trajectories import CarPath

Damage = Callable[[Path], None]


def fast_cfg() -> Config:
    """Small camera, one 18 m leg (62 control steps), 40 TD3 steps on the fast path with exact
    boxes (so CAPS' spatial noise is given, as config/smoke.yaml gives it)."""
    return config_with(
        camera={"width": 320, "height": 180},
        env={"box": "projected", "box_noise": "none", "relocate_steps": 10},
        td3={"random_steps": 20, "noise_steps": 10, "policy_steps": 10, "train_freq": 10,
             "gradient_steps": 2, "batch_size": 16, "caps_sigma": EXACT_BOXES_CAPS_SIGMA},
        trajectories={"short": {"waypoints": [[30, 100], [45, 110]]}}, evaluate=["short"])


@pytest.fixture(scope="module")
def outputs(tmp_path_factory) -> dict[str, object]:
    """Real outputs written as the jobs write them, and the config and counts behind them."""
    cfg, out = fast_cfg(), tmp_path_factory.mktemp("outputs")
    rows_per_step = cfg.physics_steps_per_control // cfg.physics_steps_per_log
    log = run_rollout(cfg, "short", make_controller(cfg, "pd", {}),
                      make_perception(cfg, "oracle", {}), seed=0, progress=False)
    log.to_csv(out / "seed0.csv", index=False)
    write_json(out / "seed0.json", {**tracking_metrics(log), **command_diagnostics(
        log, rows_per_step)})
    training = train_td3(cfg, make_perception(cfg, "oracle", {}), seed=0, progress=False)
    training.save(out / "model.zip", out / "training.csv")
    noise = BoxNoise({q: ErrorModel(0.01, 0.5, 0.05) for q in ("cx", "cy", "w", "h")}, 0.0, 13)
    noise.save(out / "box_noise.json")
    path = CarPath(cfg.trajectories["short"], cfg.vehicle)
    expected = rollout_rows(path.duration, cfg.sim.end_hold_s, cfg.sim.control_period_s,
                            rows_per_step)
    return {"cfg": cfg, "dir": out, "rows": expected, "steps": cfg.td3.total_steps}


def damaged(outputs: dict[str, object], name: str, tmp_path: Path, damage: Damage) -> Path:
    """A copy of the output `name` in `tmp_path` after `damage`."""
    path = tmp_path / name
    path.write_bytes((outputs["dir"] / name).read_bytes())  # type: ignore[operator]
    damage(path)
    return path


# --- the damages, each a file operation --------------------------------------------------------

def empty(path: Path) -> None:
    path.write_bytes(b"")


def cut_in_half(path: Path) -> None:
    """Keep the first half of the bytes; for a text file, end mid-line (a lost tail rarely
    ends on a line break)."""
    data = path.read_bytes()
    half = data[: len(data) // 2]
    while half.endswith(b"\n"):
        half = half[:-1]
    path.write_bytes(half)


def cut_at_a_line(path: Path) -> None:
    """Keep whole lines only, the first 60 % of them: the one cut that every row survives."""
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[: int(0.6 * len(lines))]))


def header_only(path: Path) -> None:
    path.write_text(path.read_text().splitlines(keepends=True)[0])


def binary(path: Path) -> None:
    path.write_bytes(bytes(range(256)) * 8)


def edit_csv(edit: Callable[[pd.DataFrame], pd.DataFrame]) -> Damage:
    def damage(path: Path) -> None:
        edit(pd.read_csv(path)).to_csv(path, index=False)
    return damage


def set_cell(column: str, row: int, value: object) -> Damage:
    def edit(table: pd.DataFrame) -> pd.DataFrame:
        table[column] = table[column].astype(object)
        table.loc[row, column] = value
        return table
    return edit_csv(edit)


def edit_json(edit: Callable[[dict], object]) -> Damage:
    def damage(path: Path) -> None:
        path.write_text(json.dumps(edit(json.loads(path.read_text()))))
    return damage


def expect(error: type[Exception], path: Path, what: str, read: Callable[[], object]) -> None:
    """`read()` raises `error` naming `path` and saying `what` (a regular expression)."""
    with pytest.raises(error) as info:
        read()
    message = str(info.value)
    assert str(path) in message, message
    assert re.search(what, message), message


# --- rollout CSV -> metrics job -------------------------------------------------------------

def test_a_whole_rollout_log_is_read_and_its_length_is_the_rollouts(outputs):
    # The metrics job's expected row count is the rollout's own: ceil(18.5 s / 0.3 s) = 62
    # control steps of 3 rows.
    log = read_rollout_log(outputs["dir"] / "seed0.csv", outputs["rows"])
    assert len(log) == outputs["rows"] == 62 * 3
    assert tracking_metrics(log)["Zdif"] < 0.1


ROLLOUT_DAMAGE = [
    ("empty", empty, r"is empty \(0 bytes\)"),
    ("header only", header_only, r"has 0 rows"),
    ("cut in half", cut_in_half, r"not a finite number .* cut or damaged"),
    ("cut at a line", cut_at_a_line, r"has 111 rows, the rollout logs 186"),
    ("not text", binary, r"not a readable CSV|lacks the column"),
    ("column lost", edit_csv(lambda t: t.drop(columns=["visible_fraction", "drone_vy"])),
     r"lacks the column\(s\) drone_vy, visible_fraction"),
    ("t not a number", set_cell("t", 5, "0.5x"), r"column t is not a finite number .*row 6"),
    ("t not uniform", edit_csv(lambda t: t.drop(index=40)),
     r"t is not sampled uniformly .* row 41 \(t = 4\.1"),
    ("t not from 0", edit_csv(lambda t: t.iloc[30:]), r"not sampled uniformly from 0"),
    ("detected garbled", set_cell("detected", 9, "Tr"), r"column detected .*row 10"),
]


@pytest.mark.parametrize("damage, what", [(d, w) for _, d, w in ROLLOUT_DAMAGE],
                         ids=[name for name, _, _ in ROLLOUT_DAMAGE])
def test_damaged_rollout_log_is_named_by_the_metrics_reader(outputs, tmp_path, damage, what):
    path = damaged(outputs, "seed0.csv", tmp_path, damage)
    expect(RolloutLogError, path, what, lambda: read_rollout_log(path, outputs["rows"]))


def test_missing_rollout_log_is_named(tmp_path):
    path = tmp_path / "rollouts" / "square" / "pd" / "seed0.csv"
    expect(RolloutLogError, path, "does not exist", lambda: read_rollout_log(path))


# --- metrics json -> tables job ---------------------------------------------------------------

METRICS_DAMAGE = [
    ("empty", empty, r"is empty"),
    ("blank", lambda p: p.write_text("\n  \n"), r"is empty"),
    ("cut in half", cut_in_half, r"is not JSON"),
    ("not JSON", lambda p: p.write_text("<html>503</html>"), r"is not JSON"),
    ("not text", binary, r"cannot be read: .*utf-8"),
    ("a list", edit_json(lambda v: list(v.values())), r"holds a list"),
    ("metric lost", edit_json(lambda v: {k: x for k, x in v.items() if k != "JvY"}),
     r"lacks JvY"),
    ("metric null", edit_json(lambda v: {**v, "Xdif": None}), r"Xdif is None, not a finite"),
    ("metric text", edit_json(lambda v: {**v, "Ydif": "2.4"}), r"Ydif is '2.4'"),
    ("metric NaN", edit_json(lambda v: {**v, "Zdif": math.nan}), r"Zdif is nan"),
    ("diagnostic text", edit_json(lambda v: {**v, "seen": "all"}), r"seen is 'all', not a "
                                                                   r"number"),
]


@pytest.mark.parametrize("damage, what", [(d, w) for _, d, w in METRICS_DAMAGE],
                         ids=[name for name, _, _ in METRICS_DAMAGE])
def test_damaged_metrics_json_is_named_by_the_tables_reader(outputs, tmp_path, damage, what):
    good = outputs["dir"] / "seed0.json"
    path = damaged(outputs, "seed0.json", tmp_path, damage)
    runs = [(Run("short", "pd", 0), good), (Run("short", "td3", 0), path)]
    expect(MetricsFileError, path, what, lambda: read_metrics(runs))


def test_whole_metrics_json_is_read(outputs):
    table = read_metrics([(Run("short", "pd", 0), outputs["dir"] / "seed0.json")])
    assert table.loc[0, "Zdif"] < 0.1 and table.loc[0, "seen"] == 1.0


# --- model.zip -> rollouts and Fig. 17 ---------------------------------------------------------

@pytest.mark.parametrize("damage, what", [(cut_in_half, "not a readable stable-baselines3"),
                                          (empty, "not a readable stable-baselines3")],
                         ids=["cut in half", "empty"])
def test_damaged_model_zip_is_named_by_load_model(outputs, tmp_path, damage, what):
    whole = load_model(outputs["dir"] / "model.zip")
    # The configured stack of (s1, s2) and the previous command (one frame in the study).
    assert whole.observation_space.shape == (4 * outputs["cfg"].td3.frame_stack,)
    path = damaged(outputs, "model.zip", tmp_path, damage)
    assert path.stat().st_size < (outputs["dir"] / "model.zip").stat().st_size
    expect(ModelFileError, path, what, lambda: load_model(path))
    cfg = outputs["cfg"]
    expect(ModelFileError, path, what,
           lambda: TD3Controller(path, cfg.sim.max_speed, cfg.td3, residual_base(cfg)))


# --- training.csv -> Fig. 10 and the report -----------------------------------------------------

TRAINING_DAMAGE = [
    ("empty", empty, r"is empty \(0 bytes\)"),
    ("header only", header_only, r"header and no rows"),
    ("cut in half", cut_in_half, r"not a finite number|detected holds values"),
    ("cut at a line", cut_at_a_line, r"has 23 steps, the training ran 40"),
    ("not text", binary, r"not a readable CSV|lacks the column"),
    ("column lost", edit_csv(lambda t: t.drop(columns=["reward"])), r"lacks the column\(s\) "
                                                                     r"reward"),
    ("reward not a number", set_cell("reward", 3, "-0.5e"), r"reward is not a finite number "
                                                            r"on data row 4"),
    ("step skipped", edit_csv(lambda t: t.drop(index=17)), r"data row 18 has step 18, not 17"),
    ("detected garbled", set_cell("detected", 2, "Fal"), r"detected holds values other"),
]


@pytest.mark.parametrize("damage, what", [(d, w) for _, d, w in TRAINING_DAMAGE],
                         ids=[name for name, _, _ in TRAINING_DAMAGE])
def test_damaged_training_log_is_named_by_its_reader(outputs, tmp_path, damage, what):
    path = damaged(outputs, "training.csv", tmp_path, damage)
    expect(TrainingLogError, path, what, lambda: read_training_log(path, outputs["steps"]))


def test_whole_training_log_is_read(outputs):
    log = read_training_log(outputs["dir"] / "training.csv", outputs["steps"])
    assert log["step"].tolist() == list(range(40))


def test_report_refuses_a_training_log_shorter_than_its_provenance(outputs, tmp_path):
    # The report reads the step count from the training's provenance.json.
    from vtd3.analysis.report import td3_training

    path = damaged(outputs, "training.csv", tmp_path, cut_at_a_line)
    prov = tmp_path / "provenance.json"
    prov.write_text(json.dumps({"seed": 0, "steps": 40, "perception": "oracle",
                                "wall_time_s": 7.0}))
    expect(TrainingLogError, path, "has 23 steps, the training ran 40",
           lambda: td3_training([path], [prov]))


# --- box_noise.json -> TD3 training and the report --------------------------------------------

BOX_NOISE_DAMAGE = [
    ("empty", empty, r"cannot be read"),
    ("cut in half", cut_in_half, r"cannot be read: JSONDecodeError"),
    ("not JSON", lambda p: p.write_text("errors: none"), r"cannot be read: JSONDecodeError"),
    ("quantity lost", edit_json(lambda v: {**v, "errors": {"cx": v["errors"]["cx"]}}),
     r"cannot be read: KeyError\('cy'\)"),
    ("count lost", edit_json(lambda v: {k: x for k, x in v.items() if k != "samples"}),
     r"KeyError\('samples'\)"),
    ("rate text", edit_json(lambda v: {**v, "miss_rate": "low"}), r"ValueError"),
]


@pytest.mark.parametrize("damage, what", [(d, w) for _, d, w in BOX_NOISE_DAMAGE],
                         ids=[name for name, _, _ in BOX_NOISE_DAMAGE])
def test_damaged_box_noise_is_named_by_load_box_noise(outputs, tmp_path, damage, what):
    assert load_box_noise(outputs["dir"] / "box_noise.json").samples == 13
    path = damaged(outputs, "box_noise.json", tmp_path, damage)
    expect(BoxNoiseError, path, what, lambda: load_box_noise(path))
