"""Bad input never runs: what users get wrong is refused before any job, naming the key.

Three parts:

- `BAD_CONFIGS`, one table of overlays a user might write, each refused by `load_config` and
  (all but the near-repeats in `LOAD_CONFIG_ONLY`) by `snakemake -n`, in a copy of the
  repository so that nothing lands in the user's results/;
- NaN and infinities in every numeric key found by walking `config/schema.yaml`, so that a key
  added later is covered without editing this file;
- the trajectory physics of `vtd3.config.checks` at its boundaries (speed margin, clearances).
"""

from __future__ import annotations

import copy
import math
import subprocess
import sys
from collections.abc import Iterator, Mapping
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import ROOT, config_with, copy_repo

from vtd3.config import SCHEMA_PATH, ConfigError, load_config, merge, read_yaml, validate
from vtd3.config import checks as config_checks

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
DRY_RUN_TIMEOUT_S = 120

# (id, overlay merged on config/config.yaml, the key the message must name). Unknown keys are
# named by their own path (the message names the parent and the unexpected key).
BAD_CONFIGS: list[tuple[str, str, str]] = [
    ("type-string-for-integer", "sim: {physics_hz: fast}", "sim/physics_hz"),
    ("type-quoted-number", "sim: {max_speed: '6'}", "sim/max_speed"),
    ("type-scalar-for-list", "seeds: 0", "seeds"),
    ("range-drone-too-fast", "sim: {max_speed: 50}", "sim/max_speed"),
    ("range-negative-duration", "vehicle: {segment_s: -16.5}", "vehicle/segment_s"),
    ("range-negative-seed", "seeds: [0, -1]", "seeds/1"),
    ("range-imgsz-not-multiple-of-32", "detector: {imgsz: 400}", "detector/imgsz"),
    ("range-reversed-pair", "dataset: {distance_m: [80, 10]}", "dataset/distance_m"),
    ("range-accel-fills-segment", "vehicle: {accel_s: 9}", "vehicle/accel_s"),
    # Every [low, high] pair of the schema (vtd3.config.checks.RANGES) reversed.
    ("range-reversed-altitude", "dataset: {altitude_m: [10, 2]}", "dataset/altitude_m"),
    ("range-reversed-visible", "dataset: {occluded_visible: [0.75, 0.25]}",
     "dataset/occluded_visible"),
    ("range-reversed-placement", "env: {distance_range: [80, 30]}", "env/distance_range"),
    ("range-reversed-legs", "env: {legs: [3, 1]}", "env/legs"),
    ("range-reversed-env-leg", "env: {leg_length: [60, 20]}", "env/leg_length"),
    ("range-reversed-pause", "env: {pause_range: [4, 0.5]}", "env/pause_range"),
    ("range-reversed-tuning-leg", "pd_search: {leg_length: [60, 40]}", "pd_search/leg_length"),
    ("range-reversed-heading", "pd_search: {heading_deg: [90, 0]}", "pd_search/heading_deg"),
    ("range-reversed-kp", "pd_search: {kp_range: [80, 4]}", "pd_search/kp_range"),
    ("range-reversed-kd", "pd_search: {kd_range: [10, 0]}", "pd_search/kd_range"),
    ("tuning-range-misses-hand-gain", "pd_search: {kp_range: [30, 80]}", "pd_search/kp_range"),
    # Clocks that do not nest.
    ("control-period-not-whole-steps", "sim: {control_period_s: 0.301}", "sim/control_period_s"),
    ("log-period-not-whole-steps", "sim: {log_period_s: 0.11}", "sim/log_period_s"),
    ("control-period-not-whole-logs", "sim: {log_period_s: 0.125}", "sim/control_period_s"),
    ("pos-rate-not-dividing-physics", "px4: {pos_rate_hz: 50}", "px4/pos_rate_hz"),
    # What the camera cannot see.
    ("camera-near-beyond-far", "camera: {near: 400}", "camera/near"),
    ("follow-distance-beyond-far", "camera: {far: 35}", "sim/desired_distance"),
    ("placement-beyond-far", "camera: {far: 60}", "env/distance_range/1"),
    ("dataset-beyond-far", "{camera: {far: 100}, dataset: {distance_m: [10, 120]}}",
     "dataset/distance_m/1"),
    # PX4 limits out of order.
    ("hover-below-min-thrust", "px4: {MPC_THR_MIN: 0.6}", "px4/MPC_THR_HOVER"),
    ("hover-above-max-thrust", "px4: {MPC_THR_MAX: 0.4}", "px4/MPC_THR_HOVER"),
    ("xy-margin-leaves-no-hover", "px4: {MPC_THR_MAX: 0.7, MPC_THR_XY_MARG: 0.5}",
     "px4/MPC_THR_XY_MARG"),
    ("speed-above-px4-limit", "px4: {MPC_XY_VEL_MAX: 5}", "sim/max_speed"),
    # Detector, tracker and TD3 settings that do not fit one another.
    ("no-training-image", "dataset: {val_fraction: 0.999}", "dataset/val_fraction"),
    ("warmup-fills-training", "detector: {epochs: 3}", "detector/warmup_epochs"),
    ("batch-above-nominal-batch", "detector: {batch: 32}", "detector/batch"),
    ("torch-runtime-int8", "detector: {runtime: torch}", "detector/precision"),
    ("tracker-low-above-high", "tracker: {track_low_thresh: 0.5}", "tracker/track_low_thresh"),
    ("new-track-below-high", "tracker: {new_track_thresh: 0.1}", "tracker/new_track_thresh"),
    ("td3-no-steps", "td3: {random_steps: 0, noise_steps: 0, policy_steps: 0}", "td3"),
    ("td3-batch-above-buffer", "td3: {buffer_size: 32}", "td3/batch_size"),
    ("increment-without-command", "td3: {action: increment, observe_command: false}",
     "td3/action"),
    ("base-command-without-residual", "td3: {action: absolute, observe_base_command: true}",
     "td3/observe_base_command"),
    ("caps-on-command-without-base", "td3: {caps_on: command}", "td3/caps_on"),
    ("caps-on-command-without-temporal",
     "td3: {caps_on: command, observe_base_command: true, caps_temporal: 0.0}", "td3/caps_on"),
    ("integral-that-never-leaks", "td3: {observe_integral: 1.0}", "td3/observe_integral"),
    ("privileged-critic-car-faster-than-max",
     "{td3: {privileged_critic: true}, env: {leg_length: [20.0, 80.0]}}",
     "td3/privileged_critic"),
    ("near-beyond-far-state", "reward: {near_s1: 2.0}", "reward/near_s1"),
    ("losing-the-car-pays", "reward: {lost_target: -100}", "reward/lost_target"),
    ("losing-the-car-pays-privileged", "reward: {form: privileged}", "reward/lost_target"),
    ("losing-the-car-pays-x-weight", "reward: {change_weights: [3.0, 1.0]}",
     "reward/lost_target"),
    ("losing-the-car-pays-jerk", "reward: {change_of: acceleration}", "reward/lost_target"),
    ("change-term-without-form", "reward: {form: paper, lost_target: -150, change_of: velocity}",
     "reward/change_of"),
    ("gpu-with-cpu-runtime", "device: cuda", "detector/runtime"),
    ("unknown-key-px4-typo", "px4: {MPC_XY_VEL_P: 1.0}", "px4/MPC_XY_VEL_P"),
    ("unknown-key-top-level", "trajectorys: {}", "trajectorys"),
    ("unknown-key-in-wall", "trajectories: {square_wave: {walls: [{x: 55, y: 95, widht: 8}]}}",
     "trajectories/square_wave/walls/0/widht"),
    ("unknown-controller", "controllers: [pd, lqr]", "controllers/1"),
    ("unknown-perception", "perception: lidar", "perception"),
    ("unknown-trajectory-evaluated", "evaluate: [triangular, zigzag]", "evaluate/1"),
    ("bad-trajectory-name", "trajectories: {Fast-Lane: {waypoints: [[30, 100], [60, 100]]}}",
     "trajectories"),
    ("empty-seeds", "seeds: []", "seeds"),
    ("empty-evaluate", "evaluate: []", "evaluate"),
    ("one-waypoint", "trajectories: {loop: {waypoints: [[30, 100]]}}",
     "trajectories/loop/waypoints"),
    ("waypoint-three-numbers", "trajectories: {loop: {waypoints: [[30, 100, 0], [60, 100]]}}",
     "trajectories/loop/waypoints/0"),
    ("duplicate-seeds", "seeds: [0, 0]", "seeds"),
    ("duplicate-evaluate", "evaluate: [square, square]", "evaluate"),
    ("heldout-also-evaluated", "heldout: [square]", "heldout/0"),
    ("unknown-trajectory-heldout", "heldout: [zigzag]", "heldout/0"),
    ("confidence-of-one", "report: {confidence: 1.0}", "report/confidence"),
    ("unknown-bootstrap-method", "report: {bootstrap_method: jackknife}",
     "report/bootstrap_method"),
    ("too-few-resamples", "report: {bootstrap_resamples: 10}", "report/bootstrap_resamples"),
    ("video-not-evaluated", "report: {videos: [square, zigzag]}", "report/videos/1"),
    ("nan-max-speed", "sim: {max_speed: .nan}", "sim/max_speed"),
    ("nan-control-period", "sim: {control_period_s: .nan}", "sim/control_period_s"),
    ("inf-gain", "px4: {MC_ROLL_P: .inf}", "px4/MC_ROLL_P"),
    ("nan-waypoint", "trajectories: {square: {waypoints: [[30, 100], [.nan, 100]]}}",
     "trajectories/square/waypoints/1/0"),
    ("car-at-400-m-s", "trajectories: {fast: {waypoints: [[30, 100], [5000, 100]]}}",
     "trajectories/fast/waypoints/1"),
    ("leg-too-long-for-drone", "trajectories: {long: {waypoints: [[10, 100], [190, 100]]}}",
     "trajectories/long/waypoints/1"),
    ("drone-slower-than-car", "sim: {max_speed: 3.0}", "trajectories/triangular/waypoints/1"),
    ("zero-length-leg",
     "trajectories: {stutter: {waypoints: [[30, 100], [80, 100], [80, 100], [30, 100]]}}",
     "trajectories/stutter/waypoints/2"),
    ("waypoint-off-ground", "trajectories: {cliff: {waypoints: [[30, 100], [30, 60], [-10, 60]]}}",
     "trajectories/cliff/waypoints/2"),
    ("car-overhangs-ground-edge",
     "trajectories: {edge: {waypoints: [[30, 100], [30, 60], [1, 60]]}}",
     "trajectories/edge/waypoints/2"),
    ("wall-off-ground", "trajectories: {square_wave: {walls: [{x: 250, y: 95}]}}",
     "trajectories/square_wave/walls/0"),
    ("wall-on-path", "trajectories: {square_wave: {walls: [{x: 55, y: 100}]}}",
     "trajectories/square_wave/walls/0"),
    ("wall-grazes-car", "trajectories: {square_wave: {walls: [{x: 55, y: 99.0}]}}",
     "trajectories/square_wave/walls/0"),
    ("wall-without-y", "trajectories: {square_wave: {walls: [{x: 55}]}}",
     "trajectories/square_wave/walls/0"),
    ("missing-weights-file", "detector: {weights: weights/coco.pt}", "detector/weights"),
    ("weights-is-a-folder", "detector: {weights: config}", "detector/weights"),
]
IDS = [row[0] for row in BAD_CONFIGS]


def names_key(text: str, key: str) -> bool:
    """Whether an error message names `key`: ours ('sim/max_speed'), Snakemake's schema message
    (instance['sim']['max_speed']), or for an unknown key its parent and "'leaf' was unexpected"."""
    if f"'{key}'" in text:
        return True
    parts = key.split("/")
    instance = "".join(f"[{p}]" if p.isdigit() else f"['{p}']" for p in parts)
    if f"instance{instance}" in text:
        return True
    parent, leaf = parts[:-1], parts[-1]
    unexpected = f"'{leaf}' was unexpected" in text
    return unexpected and (not parent or names_key(text, "/".join(parent)))


def test_the_table_is_large_and_distinct():
    assert len(BAD_CONFIGS) >= 20
    assert len(set(IDS)) == len(IDS)
    assert len({overlay for _, overlay, _ in BAD_CONFIGS}) == len(BAD_CONFIGS)


@pytest.mark.parametrize(("overlay", "key"), [row[1:] for row in BAD_CONFIGS], ids=IDS)
def test_load_config_refuses_and_names_the_key(overlay, key, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # relative files (weights) resolve as in a fresh checkout
    (tmp_path / "config").mkdir()
    raw = merge(read_yaml(ROOT / "config" / "config.yaml"), yaml.safe_load(overlay))
    with pytest.raises(ConfigError) as err:
        load_config(raw)
    assert names_key(str(err.value), key), str(err.value)


# Rows that `snakemake -n` skips: each repeats the mechanism of a row above it (same check, same
# kind of key), and a dry run costs 2.5-5 s; `load_config`, which the workflow calls at parse
# time, still refuses every one of them.
LOAD_CONFIG_ONLY = {
    "type-quoted-number", "range-negative-seed", "range-imgsz-not-multiple-of-32",
    "unknown-perception", "waypoint-three-numbers", "empty-evaluate", "duplicate-evaluate",
    "leg-too-long-for-drone", "car-overhangs-ground-edge", "wall-grazes-car", "wall-without-y",
    "weights-is-a-folder", "range-negative-duration", "one-waypoint", "unknown-trajectory-heldout",
    "confidence-of-one", "unknown-bootstrap-method", "too-few-resamples",
    "video-not-evaluated", "range-reversed-altitude", "range-reversed-visible",
    "range-reversed-placement", "range-reversed-legs", "range-reversed-env-leg",
    "range-reversed-pause", "range-reversed-tuning-leg", "range-reversed-heading",
    "range-reversed-kp", "range-reversed-kd", "tuning-range-misses-hand-gain",
    "control-period-not-whole-steps", "log-period-not-whole-steps",
    "pos-rate-not-dividing-physics", "follow-distance-beyond-far", "placement-beyond-far",
    "dataset-beyond-far", "hover-above-max-thrust", "xy-margin-leaves-no-hover",
    "speed-above-px4-limit", "warmup-fills-training", "batch-above-nominal-batch",
    "torch-runtime-int8", "new-track-below-high", "td3-no-steps", "td3-batch-above-buffer",
    "increment-without-command", "base-command-without-residual",
    "caps-on-command-without-base", "caps-on-command-without-temporal",
    "integral-that-never-leaks", "near-beyond-far-state", "losing-the-car-pays",
    "losing-the-car-pays-privileged", "losing-the-car-pays-x-weight", "losing-the-car-pays-jerk",
    "gpu-with-cpu-runtime", "privileged-critic-car-faster-than-max",
}
DRY_RUN_ROWS = [row for row in BAD_CONFIGS if row[0] not in LOAD_CONFIG_ONLY]


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory) -> Path:
    """The working tree as git sees it (conftest.copy_repo), without any results: the
    dry runs parse this copy's Snakefile and import its src/ (workflow/rules/common.smk puts it
    first)."""
    work = copy_repo(tmp_path_factory.mktemp("wf"))
    assert _results(work) <= {"results/README.md"}
    return work


def _results(work: Path) -> set[str]:
    return {str(p.relative_to(work)) for p in (work / "results").rglob("*") if p.is_file()}


def _dry_run(work: Path, *configfiles: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [SNAKEMAKE, "-n", "--cores", "2", "--configfile", "config/config.yaml", *configfiles],
        cwd=work, capture_output=True, text=True, timeout=DRY_RUN_TIMEOUT_S,
    )


@pytest.fixture(scope="module")
def dry_runs(repo_copy) -> dict[str, tuple[int, str, set[str]]]:
    """`snakemake -n` of every row in `DRY_RUN_ROWS`: id -> (return code, output, files under
    results/ afterwards). Two at a time: each is mostly Python start-up and parsing."""

    def dry_run(row: tuple[str, str, str]) -> tuple[str, tuple[int, str, set[str]]]:
        name, overlay, _ = row
        (repo_copy / f"bad_{name}.yaml").write_text(overlay + "\n")
        run = _dry_run(repo_copy, f"bad_{name}.yaml")
        return name, (run.returncode, run.stderr + run.stdout, _results(repo_copy))

    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(dry_run, DRY_RUN_ROWS))


def test_every_range_of_the_schema_has_a_reversed_row():
    keys = {key for name, _, key in BAD_CONFIGS if name.startswith("range-reversed")}
    assert keys >= {f"{section}/{key}" for section, key in config_checks.RANGES}


def test_most_rows_go_through_snakemake():
    assert len(DRY_RUN_ROWS) >= 20
    assert set(IDS) >= LOAD_CONFIG_ONLY


@pytest.mark.parametrize(("name", "key"), [(row[0], row[2]) for row in DRY_RUN_ROWS],
                         ids=[row[0] for row in DRY_RUN_ROWS])
def test_snakemake_refuses_before_any_job(dry_runs, name, key):
    code, out, results = dry_runs[name]
    assert code != 0, out[-2000:]
    assert names_key(out, key), out[-2000:]
    assert results <= {"results/README.md"}, results


def test_a_missing_overlay_file_is_named(repo_copy):
    run = _dry_run(repo_copy, "nothere.yaml")
    assert run.returncode != 0
    assert "nothere.yaml" in run.stderr + run.stdout
    assert _results(repo_copy) <= {"results/README.md"}


# ----------------------------------------------------------------------------- NaN, infinities


def _resolve(node: Mapping[str, Any], schema: Mapping[str, Any]) -> Mapping[str, Any]:
    while "$ref" in node:
        ref = node["$ref"]
        assert ref.startswith("#/"), ref
        target: Any = schema
        for part in ref[2:].split("/"):
            target = target[part]
        node = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
    return node


def numeric_keys(node: Mapping[str, Any], schema: Mapping[str, Any],
                 path: tuple[str | int, ...], example: Any) -> Iterator[tuple[str | int, ...]]:
    """Key paths of every number and integer the schema allows: through `properties`, `$ref`,
    `oneOf`/`anyOf` alternatives, arrays (at index 0) and free-named objects (trajectories, at the
    name in `example`, the default config, with the most content: one with walls)."""
    node = _resolve(node, schema)
    types = node.get("type", [])
    types = {types} if isinstance(types, str) else set(types)
    if types & {"number", "integer"}:
        yield path
    for key, sub in node.get("properties", {}).items():
        yield from numeric_keys(sub, schema, (*path, key), _get(example, key))
    extra = node.get("additionalProperties")
    if isinstance(extra, Mapping) and isinstance(example, Mapping) and example:
        name = max(example, key=lambda k: len(yaml.safe_dump(example[k])))
        yield from numeric_keys(extra, schema, (*path, name), example[name])
    if "items" in node:
        yield from numeric_keys(node["items"], schema, (*path, 0), _get(example, 0))
    for alternative in (*node.get("oneOf", []), *node.get("anyOf", [])):
        yield from numeric_keys(alternative, schema, path, example)


def _get(node: Any, key: str | int) -> Any:
    if isinstance(node, Mapping):
        return node.get(key)
    if isinstance(node, list) and isinstance(key, int) and len(node) > key:
        return node[key]
    return None


def _set(cfg: dict[str, Any], path: tuple[str | int, ...], value: float) -> None:
    """Put `value` at `path`; an array the config does not hold (a null default) becomes a pair
    of `value`, the shortest array the schema's pairs allow."""
    node: Any = cfg
    for i, key in enumerate(path[:-1]):
        if isinstance(path[i + 1], int) and not isinstance(node[key], list):
            node[key] = [value, value]
            return
        node = node[key]
    node[path[-1]] = value


SCHEMA = yaml.safe_load(SCHEMA_PATH.read_text())
BASE = validate(read_yaml(ROOT / "config" / "config.yaml"))
NUMERIC = list(dict.fromkeys(numeric_keys(SCHEMA, SCHEMA, (), BASE)))
NUMERIC_IDS = ["/".join(map(str, p)) for p in NUMERIC]


def test_the_schema_walk_finds_the_numeric_keys():
    found = set(NUMERIC_IDS)
    assert {"sim/max_speed", "sim/physics_hz", "drone/inertia/0", "px4/MC_ROLL_P", "seeds/0",
            "pd/kp/0", "vehicle/color/0", "trajectories/square_wave/waypoints/0/0",
            "trajectories/square_wave/walls/0/x", "trajectories/square_wave/walls/0/thickness",
            } <= found
    assert len(found) == len(NUMERIC) > 100


@pytest.fixture(scope="module")
def schema_parsed_once():
    """Parse config/schema.yaml once, not in every case: Snakemake's pure-Python YAML parse of it
    takes 0.2 s, the validation itself milliseconds. Each call gets its own copy, as it would."""
    import snakemake.utils

    load = snakemake.utils._load_configfile
    cache: dict[str, Any] = {}

    def cached(source: Any, filetype: str = "Config") -> Any:
        key = str(source)
        if key not in cache:
            cache[key] = load(source, filetype=filetype)
        return copy.deepcopy(cache[key])

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(snakemake.utils, "_load_configfile", cached)
        yield


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("path", NUMERIC, ids=NUMERIC_IDS)
def test_every_numeric_key_refuses_non_finite(schema_parsed_once, path, value):
    cfg = copy.deepcopy(BASE)
    _set(cfg, path, value)
    with pytest.raises(ConfigError) as err:
        validate(cfg)
    # The key itself; or, when a schema alternative (oneOf) refuses the whole array, the array.
    array = path
    while array and isinstance(array[-1], int):
        array = array[:-1]
    named = {f"invalid config at '{'/'.join(map(str, p))}'" for p in (path, array)}
    assert any(n in str(err.value) for n in named), str(err.value)


# ----------------------------------------------------------------------------- physics


def line(*waypoints: tuple[float, float], walls: list | None = None) -> dict[str, Any]:
    return {"trajectories": {"t": {"waypoints": [list(w) for w in waypoints],
                                   "walls": walls or []}}}


def test_the_study_trajectories_pass_with_their_margins(cfg):
    # Default vehicle: 16.5 s segments, 4 s accelerating -> cruise = length / 12.5 s; the
    # longest leg (61.5 m, the held-out polyline's third) needs 4.92 m/s, 82 % of the 6 m/s
    # drone; the paper's longest (60 m, triangular) 4.8 m/s.
    cruise_s = cfg.vehicle.segment_s - cfg.vehicle.accel_s
    limit = config_checks.CAR_SPEED_FRACTION * cfg.sim.max_speed
    speeds = [math.dist(a, b) / cruise_s for trajectory in cfg.trajectories.values()
              for a, b in zip(trajectory.waypoints, trajectory.waypoints[1:], strict=False)]
    assert max(speeds) == pytest.approx(4.922, abs=1e-3)
    assert limit == pytest.approx(5.7)
    assert max(speeds) < limit


def test_speed_margin_boundary():
    # 95 % of 6 m/s is 5.7 m/s, 71.25 m in the 12.5 s that a leg takes at its cruise speed.
    config_with(**line((30, 100), (101.2, 100)))
    with pytest.raises(ConfigError, match=r"'trajectories/t/waypoints/1': leg 0 -> 1 needs 5.71"):
        config_with(**line((30, 100), (101.4, 100)))


def test_every_trajectory_is_checked_not_only_the_evaluated():
    with pytest.raises(ConfigError, match="trajectories/unused/waypoints/1"):
        config_with(trajectories={"unused": {"waypoints": [[30, 100], [30, 100]]}},
                    evaluate=["square"])


def test_wall_clearance_is_half_the_car_width():
    # Leg along y = 100; the car is 1.8 m wide, so a wall's near face needs 0.9 m.
    # A 0.3 m thick wall centred at y = 98.9 has its face at 99.05: 0.95 m, allowed.
    config_with(**line((30, 100), (80, 100), walls=[{"x": 55, "y": 98.9}]))
    with pytest.raises(ConfigError, match=r"walls/0': .* passes 0\.85 m"):
        config_with(**line((30, 100), (80, 100), walls=[{"x": 55, "y": 99.0}]))


def test_wall_beyond_the_end_of_a_leg_counts_half_a_car():
    # The car stops with its centre on (80, 100) and its nose at x = 82.25, which needs 0.9 m
    # more: an 8 m wide wall across the road must be centred beyond x = 87.15.
    config_with(**line((30, 100), (80, 100), walls=[{"x": 87.5, "y": 100}]))
    with pytest.raises(ConfigError, match=r"walls/0': .* passes 0\.25 m"):
        config_with(**line((30, 100), (80, 100), walls=[{"x": 86.5, "y": 100}]))


@pytest.mark.parametrize(
    ("a", "b", "lo", "hi", "expected"),
    [
        ((0, 0), (10, 0), (4, -2), (6, 2), 0.0),  # crosses the box
        ((0, 3), (10, 3), (4, -2), (6, 2), 1.0),  # passes above it
        ((0, 0), (2, 0), (4, -2), (6, 2), 2.0),  # stops short of it
        ((5, 0), (5, 0), (4, -2), (6, 2), 0.0),  # a point inside
        ((6, 6), (10, 10), (3, 3), (5, 5), math.sqrt(2)),  # nearest at the box's corner
        ((0, 4), (4, 0), (3, 3), (5, 5), math.sqrt(2)),  # nearest at the box's corner (3, 3)
    ],
)
def test_segment_box_distance(a, b, lo, hi, expected):
    assert config_checks.segment_box_distance(a, b, lo, hi) == pytest.approx(expected)


def test_weights_file_that_exists_is_accepted(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "coco.pt").write_bytes(b"\x80")
    assert config_with(detector={"weights": "coco.pt"}).detector.weights == "coco.pt"
