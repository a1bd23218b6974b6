"""Shared fixtures: the validated default config and a small-camera variant for fast tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from vtd3.config import Config, load_config, merge, read_yaml

ROOT = Path(__file__).resolve().parents[1]


def config_with(**overlay: object) -> Config:
    """The default study config with `overlay` merged on top (as `--configfile` would)."""
    return load_config(merge(read_yaml(ROOT / "config" / "config.yaml"), overlay))


@pytest.fixture(scope="session")
def cfg() -> Config:
    return load_config(ROOT / "config" / "config.yaml")


@pytest.fixture(scope="session")
def small_cfg() -> Config:
    return config_with(camera={"width": 320, "height": 180})
