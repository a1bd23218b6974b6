"""The typed config: validated against `config/schema.yaml`, cross-checked (checks.py), frozen
into the dataclasses that model.py makes from that same schema; `--config` strings read again by
its types (overrides.py)."""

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
    PX4Params,
    ReportParams,
    RewardParams,
    SimParams,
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

__all__ = [
    "ConfigError", "AblationParams", "CameraParams", "Config", "DatasetParams",
    "DetectorParams", "DroneParams", "EnvParams", "load_config", "merge", "PDFrontParams",
    "PDParams", "PDSearchParams", "PX4Params", "read_yaml", "ReportParams", "RewardParams",
    "SCHEMA_PATH", "SimParams", "TD3Params", "TrackerParams", "Trajectory", "validate",
    "validate_schema", "VehicleParams", "Wall",
]
