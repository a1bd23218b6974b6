"""Config validation: defaults from the schema, the typed objects made from that same schema,
and bad values stop the run naming the key."""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml
from conftest import ROOT, config_with

import vtd3.config
from vtd3.config import (
    Config,
    ConfigError,
    TD3Params,
    Trajectory,
    Wall,
    checks,
    load_config,
    model,
    read_yaml,
)
from vtd3.perception.dataset import scenario_plan


def test_defaults_come_from_the_schema(cfg):
    assert cfg.sim.physics_hz == 240
    assert cfg.physics_steps_per_control == 72
    assert cfg.physics_steps_per_log == 24
    assert cfg.px4.MPC_XY_VEL_P_ACC == 1.8
    assert cfg.px4.MC_ROLLRATE_P == 0.15
    assert cfg.drone.start == (30.0, 60.0, 4.0)
    assert set(cfg.evaluate) == {"triangular", "square", "sawtooth", "square_wave"}
    assert len(cfg.trajectories["square_wave"].walls) == 3


BAD = [
    ({"sim": {"physics_hz": "fast"}}, "sim/physics_hz"),
    ({"vehicle": {"segment_s": -16.5}}, "vehicle/segment_s"),
    ({"evaluate": ["triangular", "zigzag"]}, "evaluate/1"),
    ({"controllers": ["pd", "lqr"]}, "controllers/1"),
    ({"px4": {"MPC_XY_VEL_P_ACC_TYPO": 1.0}}, "px4"),
    ({"camera": {"width": 10}}, "camera/width"),
    ({"seeds": [0, -1]}, "seeds/1"),
    ({"trajectories": {"loop": {"waypoints": [[0, 0]]}}}, "trajectories/loop/waypoints"),
    ({"vehicle": {"accel_s": 9.0}}, "vehicle/accel_s"),
    ({"unknown_section": 1}, "<top level>"),
    ({"env": {"leg_length": [60.0, 20.0]}}, "env/leg_length"),
    ({"env": {"legs": [0, 2]}}, "env/legs/0"),
    ({"env": {"box": "mesh"}}, "env/box"),
    ({"reward": {"form": "dense", "lost_target": -150.0}}, "reward/lost_target"),
    ({"td3": {"caps_spatial": 1.0}, "env": {"box_noise": "none"}}, "td3/caps_sigma"),
    ({"perception": "yolo_sort"}, "perception"),
    ({"ablation": {"perceptions": ["oracle", "sort"]}}, "ablation/perceptions/1"),
    ({"ablation": {"perceptions": ["yolo"]}}, "ablation/perceptions"),  # the study's alone
]


@pytest.mark.parametrize(("overlay", "key"), BAD, ids=[k for _, k in BAD])
def test_bad_config_names_the_key(overlay, key):
    with pytest.raises(ConfigError, match=key.replace("<", r"\<")):
        config_with(**overlay)


def test_lost_target_bound_follows_the_largest_change_of_command():
    """Dense reward, gamma 0.99: with absolute actions Rchange >= -1, so Wc = 16 needs a
    penalty below -1700; with increments of at most 0.25 Max, Rchange >= -1/64 and the bound is
    -(1 + 16 / 64) / 0.01 = -125."""
    dense = {"form": "dense", "dense_weights": [1.0, 16.0], "lost_target": -250.0}
    with pytest.raises(ConfigError, match=r"reward/lost_target.*-1700"):
        config_with(reward=dense)
    increment = {"action": "increment", "max_increment": 0.25, "observe_command": True}
    assert config_with(reward=dense, td3=increment).reward.lost_target == -250.0
    with pytest.raises(ConfigError, match=r"reward/lost_target.*-125\b"):
        config_with(reward={**dense, "lost_target": -120.0}, td3=increment)


@pytest.mark.parametrize(("reward", "bound"), [
    # Per-axis command weights (3, 1), each axis at most 1/2: -(1 + 4 / 2) / 0.01.
    ({"change_weights": [3.0, 1.0]}, -300.0),
    # Measured velocity: at most (A dt)^2 = (10 m/s^2 x 0.1 s)^2 = 1 (m/s)^2 an axis.
    ({"change_of": "velocity"}, -300.0),
    # A = 5 m/s^2: 0.25 (m/s)^2 an axis, -(1 + 0.5) / 0.01.
    ({"change_of": "velocity", "max_acceleration": 5.0}, -150.0),
    # Jerk: at most (2 A / dt)^2 = 4e4 (m/s^3)^2 an axis, so Wc = 1e-4: -(1 + 8) / 0.01.
    ({"change_of": "acceleration", "dense_weights": [1.0, 1e-4]}, -900.0),
    # Privileged: (Wx + Wy) D = 0.05 x 40 m = 2, plus 2 Wc / 2 = 1: -(2 + 1) / 0.01.
    ({"form": "privileged"}, -300.0),
    ({"form": "privileged", "privileged_weights": [0.1, 0.0], "change_of": "velocity",
      "change_weights": [0.0, 5.0]}, -900.0),
])
def test_lost_target_bound_follows_the_change_weights_and_terms(reward, bound):
    """gamma 0.99, the study's residual actions (a command may jump across its range), We = 1:
    a penalty just below the bound is accepted, one just above refused, naming the key and the
    bound."""
    assert config_with(reward={**reward, "lost_target": bound - 1.0}).reward.lost_target == (
        bound - 1.0)
    with pytest.raises(ConfigError, match=rf"reward/lost_target.*= {bound:.4g} for"):
        config_with(reward={**reward, "lost_target": bound + 1.0})


@pytest.mark.parametrize("reward", [{"change_of": "velocity"}, {"change_weights": [1.0, 2.0]}])
def test_the_paper_form_pays_no_change_term_to_configure(reward):
    key = next(iter(reward))
    with pytest.raises(ConfigError, match=f"reward/{key}"):
        config_with(reward={**reward, "form": "paper", "lost_target": -150.0})


def test_user_can_add_a_trajectory_without_code():
    cfg = config_with(trajectories={"zigzag": {"waypoints": [[30, 100], [50, 120], [70, 100]]}},
                      evaluate=["zigzag"])
    assert cfg.trajectories["zigzag"].waypoints[1] == (50.0, 120.0)
    assert "square" in cfg.trajectories  # the overlay adds to the study's trajectories


@pytest.mark.parametrize(("overlay", "key"), BAD[:6], ids=[k for _, k in BAD[:6]])
def test_snakemake_refuses_bad_config_before_any_job(tmp_path, overlay, key):
    """The workflow itself stops at parse time, names the key and writes nothing."""
    work = tmp_path / "wf"
    shutil.copytree(ROOT, work, ignore=shutil.ignore_patterns(
        ".git", ".venv", "results", ".snakemake", "tests", "benchmarks"))
    (work / "bad.yaml").write_text(yaml.safe_dump(overlay))
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", "1", "--configfile", "bad.yaml"],
        cwd=work, capture_output=True, text=True, timeout=300,
    )
    assert run.returncode != 0
    out = run.stderr + run.stdout
    # Snakemake's schema message says instance['sim']['physics_hz']; ours says 'sim/physics_hz'.
    parts = key.split("/")
    instance = "".join(f"[{int(p)}]" if p.isdigit() else f"['{p}']" for p in parts)
    assert f"'{key}'" in out or f"instance{instance}" in out, out[-2000:]
    assert not (work / "results" / "rollouts").exists()


def test_smoke_and_paper_overlays_are_valid():
    base = read_yaml(ROOT / "config" / "config.yaml")
    for name in ("smoke.yaml", "paper.yaml"):
        path = ROOT / "config" / name
        if path.exists():
            load_config(read_yaml(ROOT / "config" / "config.yaml", path))
    assert load_config(base).seeds == (0, 1, 2, 3, 4)  # issue 12: five seeds by default


def test_the_paper_overlay_puts_the_papers_td3_back():
    """config/paper.yaml undoes every TD3 departure config/config.yaml makes: rendered boxes of
    a parked car, the state alone, the command itself as the action, no CAPS, Eqs. 9-12."""
    cfg = load_config(read_yaml(ROOT / "config" / "config.yaml", ROOT / "config" / "paper.yaml"))
    assert (cfg.env.box, cfg.env.moving_fraction) == ("perception", 0.0)
    assert (cfg.td3.observe_command, cfg.td3.frame_stack, cfg.td3.action) == (False, 1, "absolute")
    assert (cfg.td3.observe_previous_state, cfg.td3.observe_base_command) == (False, False)
    assert cfg.td3.observe_integral is None
    assert cfg.td3.caps_temporal == cfg.td3.caps_spatial == 0.0
    assert cfg.reward.form == "paper"


# ----------------------------------------------------------------------------- the typed objects

# Fields that are no property of their schema object: a trajectory's key, the validated mapping.
NOT_IN_SCHEMA = {Trajectory: {"name"}, Config: {"raw"}}


def schema_objects() -> dict[str, dict]:
    """Every schema object with properties, by pointer: the top level, its sections, the
    definitions."""
    found = {"#": model.SCHEMA}
    for where in ("properties", "definitions"):
        for key, node in model.SCHEMA[where].items():
            if "properties" in node:
                found[f"#/{where}/{key}"] = node
    return found


def test_every_schema_object_has_its_class_and_every_class_is_public():
    assert set(model.CLASSES) == set(schema_objects())
    public = {getattr(vtd3.config, name) for name in vtd3.config.__all__}
    assert set(model.CLASSES.values()) <= public


@pytest.mark.parametrize("pointer", list(schema_objects()))
def test_every_schema_key_is_a_field_and_every_field_a_key(pointer):
    cls = model.CLASSES[pointer]
    fields = [f.name for f in dataclasses.fields(cls)]
    keys = list(schema_objects()[pointer]["properties"])
    assert set(fields) - NOT_IN_SCHEMA.get(cls, set()) == set(keys)
    assert [f for f in fields if f in keys] == keys  # in the schema's order
    assert cls.__doc__ == " ".join(schema_objects()[pointer]["description"].split())
    assert cls.__dataclass_params__.frozen


def test_field_types_follow_the_json_types():
    types = {f.name: f.type for f in dataclasses.fields(TD3Params)}
    assert types["net_arch"] == tuple[int, ...]
    assert types["learning_rate"] is float
    assert types["observe_command"] is bool
    assert types["action"] is str
    assert types["caps_sigma"] == tuple[float, float] | None
    trajectory = {f.name: f.type for f in dataclasses.fields(Trajectory)}
    assert trajectory["waypoints"] == tuple[tuple[float, float], ...]
    assert trajectory["walls"] == tuple[Wall, ...]


def test_values_are_frozen_into_tuples_and_objects(cfg):
    assert cfg.td3.net_arch == (64, 64) and isinstance(cfg.td3.net_arch, tuple)
    assert cfg.pd.kp == (20.0, 20.0) and isinstance(cfg.pd.kp, tuple)
    assert cfg.seeds == (0, 1, 2, 3, 4)
    wave = cfg.trajectories["square_wave"]
    assert wave.name == "square_wave"
    assert wave.waypoints[:2] == ((30.0, 100.0), (80.0, 100.0))
    assert all(type(v) is float for w in wave.waypoints for v in w)
    assert wave.walls[0] == Wall(x=55, y=95, width=8.0, height=5.0, thickness=0.3)
    assert cfg.td3.caps_sigma is None and cfg.report.videos is None
    assert cfg.td3.total_steps == 10000
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.td3.gamma = 0.5


# ----------------------------------------------------------------------------- cross-key rules


def test_every_pair_of_the_schema_is_a_range_or_one_value_per_axis():
    """A two-number array added to the schema must be sorted into one of these lists, so that a
    new [low, high] range is never left unchecked."""
    per_axis = {("pd", "kp"), ("pd", "kd"), ("pd", "beta"), ("pi", "kp"), ("pi", "ki"),
                ("td3", "caps_sigma"), ("reward", "dense_weights"), ("reward", "change_weights"),
                ("reward", "privileged_weights")}
    pairs = set()
    for section, node in model.SCHEMA["properties"].items():
        for key in node.get("properties", {}):
            pointer, sub = model.deref(f"#/properties/{section}/properties/{key}")
            for option in [pointer, *model.alternatives(pointer, sub)]:
                _, found = model.deref(option)
                if found.get("minItems") == found.get("maxItems") == 2:
                    pairs.add((section, key))
    assert pairs == set(checks.RANGES) | per_axis
    assert not set(checks.RANGES) & per_axis


@pytest.mark.parametrize(("images", "empty", "val"),
                         [(400, 0.04, 0.1), (24, 0.04, 0.1), (16, 0.0, 0.2), (10, 0.5, 0.1),
                          (11, 0.1, 0.9), (400, 0.04, 0.999), (30, 0.0, 0.5)])
def test_dataset_split_counts_those_the_dataset_draws(cfg, images, empty, val):
    params = dataclasses.replace(cfg.dataset, images=images, empty_fraction=empty,
                                 val_fraction=val)
    _, splits = scenario_plan(params, np.random.default_rng(0))
    expected = (splits.count("train"), splits.count("val"))
    assert checks.dataset_split(dataclasses.asdict(params)) == expected


def test_the_study_clocks_nest(cfg):
    # 0.3 s control = 3 logs of 0.1 s = 72 physics steps at 240 Hz; PX4's position loop every 5.
    assert cfg.physics_steps_per_control == 3 * cfg.physics_steps_per_log == 72
    assert cfg.sim.physics_hz / cfg.px4.pos_rate_hz == 5


def test_close_mosaic_over_epochs_is_allowed():
    """Ultralytics closes mosaic once epoch >= epochs - close_mosaic, so a close_mosaic at or
    above epochs trains every epoch without it (the smoke run's one epoch): no rule refuses it."""
    assert config_with(detector={"epochs": 1, "warmup_epochs": 0}).detector.close_mosaic == 10


def test_equal_range_ends_are_a_fixed_value():
    assert config_with(env={"distance_range": [40.0, 40.0]}).env.distance_range == (40.0, 40.0)
