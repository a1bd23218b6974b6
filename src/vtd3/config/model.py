"""Typed configuration, built once from the validated config mapping.

`config/schema.yaml` is the single home of every default, range and description. `load_config`
validates a raw mapping against it (filling defaults), checks the few cross-references a JSON
Schema cannot express, and freezes the result into dataclasses. Library code takes these
dataclasses, never a dict or the Snakemake object.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import yaml

from vtd3.config import checks
from vtd3.config.errors import ConfigError

SCHEMA_PATH = Path(__file__).resolve().parents[3] / "config" / "schema.yaml"


@dataclass(frozen=True)
class Wall:
    """An occluding wall standing on the ground, its face normal to the world y axis."""

    x: float
    y: float
    width: float
    height: float
    thickness: float


@dataclass(frozen=True)
class Trajectory:
    """A car path: straight segments between waypoints, each driven in `segment_s` seconds."""

    name: str
    waypoints: tuple[tuple[float, float], ...]
    walls: tuple[Wall, ...]


@dataclass(frozen=True)
class VehicleParams:
    length: float
    width: float
    height: float
    color: tuple[float, float, float]
    segment_s: float
    accel_s: float
    pause_s: float


@dataclass(frozen=True)
class DroneParams:
    mass: float
    arm_length: float
    inertia: tuple[float, float, float]
    rotor_thrust_coef: float
    rotor_moment_coef: float
    rotor_max_speed: float
    motor_time_constant: float
    drag_coef_xy: float
    drag_coef_z: float
    start: tuple[float, float, float]
    start_jitter: float


@dataclass(frozen=True)
class PX4Params:
    """PX4 parameters, same names and meaning as in PX4 (mc_pos_control, mc_att_control,
    mc_rate_control)."""

    MPC_XY_VEL_P_ACC: float
    MPC_XY_VEL_I_ACC: float
    MPC_XY_VEL_D_ACC: float
    MPC_Z_P: float
    MPC_Z_VEL_P_ACC: float
    MPC_Z_VEL_I_ACC: float
    MPC_Z_VEL_D_ACC: float
    MPC_Z_VEL_MAX_UP: float
    MPC_Z_VEL_MAX_DN: float
    MPC_XY_VEL_MAX: float
    MPC_VELD_LP: float
    MPC_TILTMAX_AIR: float
    MPC_THR_HOVER: float
    MPC_THR_MIN: float
    MPC_THR_MAX: float
    MPC_THR_XY_MARG: float
    MC_ROLL_P: float
    MC_PITCH_P: float
    MC_YAW_P: float
    MC_YAW_WEIGHT: float
    MC_ROLLRATE_MAX: float
    MC_PITCHRATE_MAX: float
    MC_YAWRATE_MAX: float
    MC_ROLLRATE_P: float
    MC_ROLLRATE_I: float
    MC_ROLLRATE_D: float
    MC_RR_INT_LIM: float
    MC_PITCHRATE_P: float
    MC_PITCHRATE_I: float
    MC_PITCHRATE_D: float
    MC_PR_INT_LIM: float
    MC_YAWRATE_P: float
    MC_YAWRATE_I: float
    MC_YAWRATE_D: float
    MC_YR_INT_LIM: float
    MC_DTERM_CUTOFF: float
    pos_rate_hz: float
    altitude_sp: float
    yaw_sp_deg: float


@dataclass(frozen=True)
class CameraParams:
    width: int
    height: int
    hfov_deg: float
    pitch_deg: float
    mount: str
    forward_offset: float
    near: float
    far: float


@dataclass(frozen=True)
class SimParams:
    physics_hz: int
    control_period_s: float
    log_period_s: float
    desired_distance: float
    max_speed: float
    end_hold_s: float


@dataclass(frozen=True)
class ReportParams:
    """How the claims check judges a reproduced number, how the intervals it reads are drawn
    (vtd3.analysis.intervals), and the trajectories whose PD | TD3 video it builds (None:
    every evaluated one)."""

    tolerance_pp: float
    confidence: float
    bootstrap_resamples: int
    bootstrap_seed: int
    bootstrap_method: str
    videos: tuple[str, ...] | None


@dataclass(frozen=True)
class PDParams:
    kp: tuple[float, float]
    kd: tuple[float, float]
    lost_target: str


@dataclass(frozen=True)
class PDSearchParams:
    """The PD gain search of controller pd_tuned (`analysis/pd_search.py`): its budget, its
    tuning paths, its ranges and the boxes its rollouts see."""

    trials: int
    paths: int
    legs: int
    leg_length: tuple[float, float]
    max_turn_deg: float
    heading_deg: tuple[float, float]
    kp_range: tuple[float, float]
    kd_range: tuple[float, float]
    perception: str
    seed: int


@dataclass(frozen=True)
class PDFrontParams:
    """Fig. 18's grid of PD gains (`control/pd_search.front_grid`)."""

    grid: int


@dataclass(frozen=True)
class AblationParams:
    """The ablations outside rule all (workflow/rules/ablation.smk)."""

    perceptions: tuple[str, ...]


@dataclass(frozen=True)
class DatasetParams:
    """The rendered vehicle dataset of Section 4.1.1: how many images, which poses, which split."""

    images: int
    val_fraction: float
    empty_fraction: float
    distance_m: tuple[float, float]
    altitude_m: tuple[float, float]
    occluded_visible: tuple[float, float]
    seed: int


@dataclass(frozen=True)
class DetectorParams:
    """YOLOv8 training arguments of Section 4.1.2, under ultralytics' names."""

    model: str
    weights: str | None
    epochs: int
    batch: int
    nbs: int
    imgsz: int
    optimizer: str
    lr0: float
    lrf: float
    cos_lr: bool
    momentum: float
    weight_decay: float
    warmup_epochs: float
    fliplr: float
    scale: float
    mosaic: float
    close_mosaic: int
    threads: int
    seed: int
    runtime: str
    precision: str


@dataclass(frozen=True)
class TrackerParams:
    """BoT-SORT settings under the names of ultralytics' botsort.yaml (ReID off)."""

    track_high_thresh: float
    track_low_thresh: float
    new_track_thresh: float
    track_buffer: int
    match_thresh: float
    fuse_score: bool
    gmc_method: str
    gmc_downscale: int


@dataclass(frozen=True)
class EnvParams:
    """The TD3 training environment: where the car is placed, how often and whether it drives
    (Section 4.2.1), and where its boxes come from."""

    relocate_steps: int
    distance_range: tuple[float, float]
    lateral_fraction: float
    box: str
    box_noise: str
    moving_fraction: float
    legs: tuple[int, int]
    leg_length: tuple[float, float]
    max_turn_deg: float
    pause_range: tuple[float, float]


@dataclass(frozen=True)
class RewardParams:
    """Weights, unit v and thresholds of the reward of Section 3.4.4, Eqs. (9)-(12)."""

    weights: tuple[float, float, float]
    unit: float
    far_state: float
    fast_fraction: float
    near_s1: float
    near_s2: float
    still_speed: float
    stability_axes: str
    form: str
    dense_weights: tuple[float, float]
    lost_target: float


@dataclass(frozen=True)
class TD3Params:
    """Table 2 of the paper, its three training stages, and the TD3 constants it leaves out."""

    net_arch: tuple[int, ...]
    learning_rate: float
    gamma: float
    buffer_size: int
    batch_size: int
    train_freq: int
    gradient_steps: int
    random_steps: int
    warmup: str
    pd_share: float
    noise_steps: int
    policy_steps: int
    noise_sigma: float
    noise_decay: float
    tau: float
    policy_delay: int
    target_policy_noise: float
    target_noise_clip: float
    frame_stack: int
    observe_command: bool
    action: str
    max_increment: float
    max_residual: float
    lost_target: str
    caps_temporal: float
    caps_spatial: float
    caps_sigma: tuple[float, float] | None

    @property
    def total_steps(self) -> int:
        """MAX_STEPS: the three stages back to back."""
        return self.random_steps + self.noise_steps + self.policy_steps


@dataclass(frozen=True)
class Config:
    seeds: tuple[int, ...]
    controllers: tuple[str, ...]
    evaluate: tuple[str, ...]
    heldout: tuple[str, ...]
    device: str
    perception: str
    sim: SimParams
    drone: DroneParams
    px4: PX4Params
    camera: CameraParams
    vehicle: VehicleParams
    pd: PDParams
    pd_search: PDSearchParams
    pd_front: PDFrontParams
    ablation: AblationParams
    report: ReportParams
    dataset: DatasetParams
    detector: DetectorParams
    tracker: TrackerParams
    env: EnvParams
    reward: RewardParams
    td3: TD3Params
    trajectories: Mapping[str, Trajectory]
    raw: Mapping[str, Any]

    @property
    def physics_dt(self) -> float:
        return 1.0 / self.sim.physics_hz

    @property
    def physics_steps_per_control(self) -> int:
        return round(self.sim.control_period_s * self.sim.physics_hz)

    @property
    def physics_steps_per_log(self) -> int:
        return round(self.sim.log_period_s * self.sim.physics_hz)

    @property
    def ablation_perceptions(self) -> tuple[str, ...]:
        """The perception ablation's perceptions: the study's own first, the reference of every
        paired change, then the others of ablation.perceptions in their order."""
        return (self.perception,
                *(p for p in self.ablation.perceptions if p != self.perception))


def _build(cls: type, section: Mapping[str, Any]) -> Any:
    """Instantiate a flat dataclass from a validated section, lists becoming tuples."""
    values = {}
    for f in fields(cls):
        v = section[f.name]
        values[f.name] = tuple(v) if isinstance(v, list) else v
    return cls(**values)


def validate(raw: Mapping[str, Any], schema_path: Path = SCHEMA_PATH) -> dict[str, Any]:
    """Validate `raw` against the schema, fill defaults and return the completed mapping.

    Uses `snakemake.utils.validate`, the same call the Snakefile makes, so a config the tests
    accept is exactly a config the workflow accepts. Raises ConfigError naming the bad key.
    """
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate as snakemake_validate

    cfg = copy.deepcopy(dict(raw))
    try:
        snakemake_validate(cfg, str(schema_path), set_default=True)
    except WorkflowError as err:
        raise ConfigError(_schema_message(err)) from None
    checks.check_finite(cfg)  # first, so that no check below computes with a NaN
    checks.check_cross_references(cfg)
    checks.check_config(cfg)  # trajectories as physics, files named
    return cfg


def _schema_message(err: Exception) -> str:
    """Condense snakemake's validation error to the jsonschema message and the key path."""
    import jsonschema

    cause = err.__cause__ or err.__context__
    if not isinstance(cause, jsonschema.ValidationError):
        return f"invalid config: {err}"
    path = "/".join(str(p) for p in cause.absolute_path) or "<top level>"
    return f"invalid config at '{path}': {cause.message}"


def merge(base: Mapping[str, Any], overlay: Mapping[str, Any]) -> dict[str, Any]:
    """Recursively overlay one config mapping on another, as `snakemake --configfile` does."""
    out = copy.deepcopy(dict(base))
    for key, value in overlay.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def read_yaml(*paths: str | Path) -> dict[str, Any]:
    """Read config files and overlay them left to right (config.yaml first, then overlays)."""
    raw: dict[str, Any] = {}
    for path in paths:
        with open(path) as fh:
            raw = merge(raw, yaml.safe_load(fh) or {})
    return raw


def load_config(source: str | Path | Mapping[str, Any]) -> Config:
    """Validate a config file (or an already-parsed mapping) and freeze it into `Config`."""
    raw = read_yaml(source) if isinstance(source, (str, Path)) else source
    cfg = validate(raw)
    trajectories = {
        name: Trajectory(
            name=name,
            waypoints=tuple(tuple(map(float, w)) for w in spec["waypoints"]),
            walls=tuple(_build(Wall, w) for w in spec["walls"]),
        )
        for name, spec in cfg["trajectories"].items()
    }
    return Config(
        seeds=tuple(cfg["seeds"]),
        controllers=tuple(cfg["controllers"]),
        evaluate=tuple(cfg["evaluate"]),
        heldout=tuple(cfg["heldout"]),
        device=cfg["device"],
        perception=cfg["perception"],
        sim=_build(SimParams, cfg["sim"]),
        drone=_build(DroneParams, cfg["drone"]),
        px4=_build(PX4Params, cfg["px4"]),
        camera=_build(CameraParams, cfg["camera"]),
        vehicle=_build(VehicleParams, cfg["vehicle"]),
        pd=_build(PDParams, cfg["pd"]),
        pd_search=_build(PDSearchParams, cfg["pd_search"]),
        pd_front=_build(PDFrontParams, cfg["pd_front"]),
        ablation=_build(AblationParams, cfg["ablation"]),
        report=_build(ReportParams, cfg["report"]),
        dataset=_build(DatasetParams, cfg["dataset"]),
        detector=_build(DetectorParams, cfg["detector"]),
        tracker=_build(TrackerParams, cfg["tracker"]),
        env=_build(EnvParams, cfg["env"]),
        reward=_build(RewardParams, cfg["reward"]),
        td3=_build(TD3Params, cfg["td3"]),
        trajectories=trajectories,
        raw=cfg,
    )
