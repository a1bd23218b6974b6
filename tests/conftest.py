"""Shared fixtures: the validated default config and a small-camera variant for fast tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from vtd3.config import Config, load_config, merge, read_yaml

ROOT = Path(__file__).resolve().parents[1]


def config_with(**overlay: object) -> Config:
    """The default study config with `overlay` merged on top (as `--configfile` would)."""
    return load_config(merge(read_yaml(ROOT / "config" / "config.yaml"), overlay))


# The training recipe the env and TD3 unit tests are about: boxes from the perception each test
# passes (rendered frames), parked cars, the paper's reward form, one observation, the command
# itself as the action, no CAPS. The study's config/config.yaml trains otherwise (variant P of
# research/td3_variants.yaml); the fast path, moving cars, the dense reward, stacking, the
# residual on PD and CAPS each have tests of their own.
RENDERED_TRAINING = {
    "env": {"box": "perception", "box_noise": "none", "moving_fraction": 0.0},
    "reward": {"form": "paper", "lost_target": -150.0},
    "td3": {"frame_stack": 1, "caps_temporal": 0.0, "caps_spatial": 0.0, "action": "absolute"},
}


# Exact boxes (env.box_noise: none) leave CAPS' spatial noise to td3.caps_sigma, which the config
# check then asks for: the smoke config's value, for every test that trains on exact boxes.
EXACT_BOXES_CAPS_SIGMA = read_yaml(ROOT / "config" / "smoke.yaml")["td3"]["caps_sigma"]


def rendered_config_with(**overlay: object) -> Config:
    """The study config with RENDERED_TRAINING, then `overlay`, merged on top."""
    return config_with(**merge(RENDERED_TRAINING, overlay))


@pytest.fixture(scope="session")
def cfg() -> Config:
    return load_config(ROOT / "config" / "config.yaml")


@pytest.fixture(scope="session")
def small_cfg() -> Config:
    return config_with(camera={"width": 320, "height": 180})


@pytest.fixture(scope="module")
def tiny_cfg() -> Config:
    """A 16-image dataset at 320 x 180 and a one-epoch detector at 160 px: the detector and
    export tests train on it in seconds."""
    return config_with(
        camera={"width": 320, "height": 180},
        dataset={"images": 16, "empty_fraction": 0.0, "val_fraction": 0.2, "seed": 1},
        detector={"epochs": 1, "batch": 8, "imgsz": 160, "warmup_epochs": 0, "threads": 2},
    )
