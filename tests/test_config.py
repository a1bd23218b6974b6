"""Config validation: defaults from the schema, and bad values stop the run naming the key."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest
import yaml
from conftest import ROOT, config_with

from vtd3.config import ConfigError, load_config, read_yaml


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
    assert cfg.td3.caps_temporal == cfg.td3.caps_spatial == 0.0
    assert cfg.reward.form == "paper"
