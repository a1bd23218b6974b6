"""The typed config: validated against `config/schema.yaml`, cross-checked (checks.py), frozen
into the dataclasses that model.py makes from that same schema; `--config` strings read again by
its types (overrides.py)."""

from vtd3.config.declared import UndeclaredConfigError, job_config
from vtd3.config.errors import ConfigError
from vtd3.config.model import (
    SCHEMA_PATH,
    AblationParams,
    CameraParams,
    Config,
    DatasetParams,
    DetectorParams,
    DroneParams,
    EnvParams,
    PDFrontParams,
    PDParams,
    PDSearchParams,
    PIFrontParams,
    PIParams,
    PX4Params,
    ReportParams,
    RewardParams,
    SimParams,
    TD3PaperParams,
    TD3Params,
    TrackerParams,
    Trajectory,
    VehicleParams,
    Wall,
    load_config,
    merge,
    read_yaml,
    validate,
    validate_schema,
)
from vtd3.config.recipes import TD3_CONTROLLERS, recipe_config

__all__ = [
    "ConfigError", "UndeclaredConfigError", "job_config", "AblationParams", "CameraParams",
    "Config", "DatasetParams", "DetectorParams", "DroneParams", "EnvParams", "load_config",
    "merge", "PDFrontParams",
    "PDParams", "PDSearchParams", "PIFrontParams", "PIParams", "PX4Params", "read_yaml",
    "ReportParams", "RewardParams", "recipe_config", "SCHEMA_PATH", "SimParams",
    "TD3_CONTROLLERS", "TD3Params", "TD3PaperParams", "TrackerParams", "Trajectory", "validate",
    "validate_schema", "VehicleParams", "Wall",
]
