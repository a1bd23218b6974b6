"""Config checks that a JSON Schema cannot express: finite numbers, the rules between keys
(names that must exist, ranges in order, clocks that nest, settings that need one another),
trajectories that a car can drive and a drone can follow, and the files a config names. Every
rule between keys lives here; each has a row in the bad-config table of tests/test_bad_config.py.

`vtd3.config.validate` calls `check_finite` right after the schema (so that no later check ever
computes with a NaN) and `check_config` after its own cross-references. Every failure raises
`ConfigError` whose message starts like the schema's: ``invalid config at 'sim/max_speed': ...``,
so a user reads one kind of message whatever the check.

Everything here reads the validated mapping (defaults filled), never the dataclasses, so it runs
before `load_config` freezes anything, and at Snakemake's parse time, before any job.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from vtd3.config.errors import ConfigError
from vtd3.ground import GROUND_CENTRE, GROUND_HALF_SIZE

CAR_SPEED_FRACTION = 0.95
"""A leg's cruise speed may be at most this fraction of `sim.max_speed`.

The drone can only close a gap at the difference between its top speed and the car's. A car
that cruises at the drone's top speed leaves the drone no way to win back the distance it lost
while the car accelerated, nor any speed for the lateral (s1) correction on top: the command
saturates and tracking fails whatever the controller. 5 % (0.3 m/s at 6 m/s) is a chosen floor,
not a derived one: it refuses only paths that cannot be followed, and leaves the study's legs,
at most 80 % (4.8 m/s), and any user path up to 5.7 m/s free."""

MIN_LEG_M = 1e-3
"""A leg shorter than this (a millimetre) counts as zero-length: the same waypoint twice. Its
heading would be noise, and the car would stand still for a whole segment."""

Point = tuple[float, float]


def _err(path: Sequence[object], message: str) -> ConfigError:
    key = "/".join(str(p) for p in path) or "<top level>"
    return ConfigError(f"invalid config at '{key}': {message}")


# ----------------------------------------------------------------------------- finite numbers


def _floats(node: object, path: tuple[object, ...]) -> Iterator[tuple[tuple[object, ...], float]]:
    """Every float in a nested mapping/list, with its key path."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            yield from _floats(value, (*path, key))
    elif isinstance(node, (list, tuple)):
        for i, value in enumerate(node):
            yield from _floats(value, (*path, i))
    elif isinstance(node, float):
        yield path, node


def check_finite(cfg: Mapping[str, Any]) -> None:
    """Reject NaN and +-infinity anywhere in the config, naming the key.

    JSON Schema's `minimum`/`maximum` compare with < and >, which are false for NaN, so a NaN
    passes every range of the schema; an infinity passes every one-sided range. Walking the
    validated mapping covers every numeric key, present and future, with no list to maintain.
    """
    for path, value in _floats(cfg, ()):
        if not math.isfinite(value):
            raise _err(path, f"{value} is not a finite number")


# ----------------------------------------------------------------------------- trajectories


def _ground() -> tuple[Point, float]:
    """The ground plane's centre and half size, from the one place that builds it."""
    return (float(GROUND_CENTRE[0]), float(GROUND_CENTRE[1])), float(GROUND_HALF_SIZE)


def _point_segment_distance(p: Point, a: Point, b: Point) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.dist(p, (ax + t * dx, ay + t * dy))


def _point_box_distance(p: Point, lo: Point, hi: Point) -> float:
    dx = max(lo[0] - p[0], 0.0, p[0] - hi[0])
    dy = max(lo[1] - p[1], 0.0, p[1] - hi[1])
    return math.hypot(dx, dy)


def _segment_crosses_box(a: Point, b: Point, lo: Point, hi: Point) -> bool:
    """Whether segment a-b meets the axis-aligned box [lo, hi] (Liang-Barsky clipping)."""
    t0, t1 = 0.0, 1.0
    for axis in (0, 1):
        d = b[axis] - a[axis]
        if d == 0:
            if not lo[axis] <= a[axis] <= hi[axis]:
                return False
            continue
        ta, tb = (lo[axis] - a[axis]) / d, (hi[axis] - a[axis]) / d
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
        if t0 > t1:
            return False
    return True


def segment_box_distance(a: Point, b: Point, lo: Point, hi: Point) -> float:
    """Shortest distance between segment a-b and the axis-aligned box [lo, hi] (0 if they meet).

    Two disjoint convex shapes are nearest at a vertex of one of them, so the distance is the
    least of the segment's ends to the box and the box's corners to the segment.
    """
    if _segment_crosses_box(a, b, lo, hi):
        return 0.0
    corners = [(lo[0], lo[1]), (lo[0], hi[1]), (hi[0], lo[1]), (hi[0], hi[1])]
    return min(
        _point_box_distance(a, lo, hi),
        _point_box_distance(b, lo, hi),
        *(_point_segment_distance(c, a, b) for c in corners),
    )


def _fmt(p: Sequence[float]) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"


def check_trajectory(
    name: str, spec: Mapping[str, Any], vehicle: Mapping[str, Any], max_speed: float
) -> None:
    """Check one trajectory as physics: legs the car can drive and the drone can follow, on the
    ground, clear of its own walls. Raises ConfigError naming the trajectory and the leg or wall.

    The car's motion is that of `vtd3.sim.trajectories.CarPath`: each leg takes `segment_s`,
    accelerating and braking uniformly for `accel_s` each, so its top (cruise) speed is
    length / (segment_s - accel_s).
    """
    (cx, cy), half = _ground()
    segment_s, accel_s = vehicle["segment_s"], vehicle["accel_s"]
    length, width = vehicle["length"], vehicle["width"]
    # The car turns in place at a waypoint, so it needs its half diagonal all around.
    reach = math.hypot(length, width) / 2
    limit = CAR_SPEED_FRACTION * max_speed
    ground = f"the ground plane (x in [{cx - half:g}, {cx + half:g}], y in [{cy - half:g}, " \
             f"{cy + half:g}] m)"
    base = ("trajectories", name)

    points: list[Point] = [(float(w[0]), float(w[1])) for w in spec["waypoints"]]
    for i, (a, b) in enumerate(itertools.pairwise(points)):
        leg = math.dist(a, b)
        where = (*base, "waypoints", i + 1)
        if leg < MIN_LEG_M:
            raise _err(where, f"leg {i} -> {i + 1} has zero length: waypoint {_fmt(b)} repeats "
                              f"waypoint {i}")
        cruise = leg / (segment_s - accel_s)
        if cruise > limit:
            raise _err(where,
                       f"leg {i} -> {i + 1} needs {cruise:.3g} m/s ({leg:.4g} m in a "
                       f"{segment_s:g} s segment with {accel_s:g} s to accelerate and to brake), "
                       f"above {CAR_SPEED_FRACTION:.0%} of sim/max_speed ({limit:.3g} of "
                       f"{max_speed:g} m/s): the drone could not keep up")
    for i, (x, y) in enumerate(points):
        if abs(x - cx) + reach > half or abs(y - cy) + reach > half:
            raise _err((*base, "waypoints", i),
                       f"waypoint {_fmt((x, y))} puts the car ({reach:.2f} m around its centre) "
                       f"off {ground}")

    for j, wall in enumerate(spec.get("walls", [])):
        hx, hy = wall["width"] / 2, wall["thickness"] / 2
        lo, hi = (wall["x"] - hx, wall["y"] - hy), (wall["x"] + hx, wall["y"] + hy)
        where = (*base, "walls", j)
        if lo[0] < cx - half or hi[0] > cx + half or lo[1] < cy - half or hi[1] > cy + half:
            raise _err(where, f"wall footprint x {lo[0]:g}..{hi[0]:g}, y {lo[1]:g}..{hi[1]:g} "
                              f"is not on {ground}")
        for i, (a, b) in enumerate(itertools.pairwise(points)):
            # The car's footprint sweeps the leg lengthened by half a car at each end (its nose
            # and tail at the waypoints) and widened by half a car on each side.
            leg = math.dist(a, b)
            ux, uy = (b[0] - a[0]) / leg, (b[1] - a[1]) / leg
            ext = length / 2
            a2, b2 = (a[0] - ext * ux, a[1] - ext * uy), (b[0] + ext * ux, b[1] + ext * uy)
            gap = segment_box_distance(a2, b2, lo, hi)
            if gap < width / 2:
                raise _err(where,
                           f"wall at {_fmt((wall['x'], wall['y']))} stands on the car's path: "
                           f"leg {i} -> {i + 1} ({_fmt(a)} to {_fmt(b)}) passes "
                           f"{gap:.2f} m from it, less than half the car's width "
                           f"({width / 2:g} m)")


def check_tuning_legs(search: Mapping[str, Any], vehicle: Mapping[str, Any],
                      max_speed: float) -> None:
    """The PD search's longest random leg must be one the drone can follow, as every configured
    trajectory's leg (`check_trajectory`): the tuning paths are drawn at run time, so their
    bound is checked here, before any job."""
    longest = search["leg_length"][1]
    cruise = longest / (vehicle["segment_s"] - vehicle["accel_s"])
    limit = CAR_SPEED_FRACTION * max_speed
    if cruise > limit:
        raise _err(("pd_search", "leg_length", 1),
                   f"a {longest:g} m tuning leg needs {cruise:.3g} m/s, above "
                   f"{CAR_SPEED_FRACTION:.0%} of sim/max_speed ({limit:.3g} of {max_speed:g} "
                   "m/s): the drone could not keep up")


# ----------------------------------------------------------------------------- files


def check_readable_file(path: Sequence[object], value: str) -> None:
    """`value` must name an existing, readable file (relative to the working directory, where
    Snakemake and every job run). Raises ConfigError naming the key."""
    file = Path(value)
    if not file.exists():
        raise _err(path, f"file {value!r} does not exist (relative paths start at {Path.cwd()})")
    if not file.is_file():
        raise _err(path, f"{value!r} is not a file")
    try:
        with open(file, "rb") as fh:
            fh.read(1)
    except OSError as err:
        raise _err(path, f"file {value!r} cannot be read: {err}") from err


# ----------------------------------------------------------------------------- device


def check_device(cfg: Mapping[str, Any]) -> None:
    """An explicit GPU (device: cuda or cuda:N) runs the loop's detector in torch: openvino and
    onnx are CPU runtimes (vtd3.perception.export), so with them the GPU would hold only the
    training while every rollout's detection stayed on the CPU. device: auto is left alone: it
    is resolved on the host of each job, which the config cannot know (vtd3.device)."""
    device, runtime = cfg["device"], cfg["detector"]["runtime"]
    if device.startswith("cuda") and runtime != "torch":
        raise _err(("detector", "runtime"),
                   f"{runtime!r} is a CPU runtime, and device is {device!r}: on a GPU the "
                   "detector runs best.pt in torch (set detector.runtime: torch and "
                   "detector.precision: fp32, or device: cpu)")


# ----------------------------------------------------------------------------- entry point


def check_config(cfg: Mapping[str, Any]) -> None:
    """The checks after the schema and the cross-references: every trajectory of the config
    (evaluated or not: a later `evaluate` may name any), and the files it names."""
    for name, spec in cfg["trajectories"].items():
        check_trajectory(name, spec, cfg["vehicle"], cfg["sim"]["max_speed"])
    check_tuning_legs(cfg["pd_search"], cfg["vehicle"], cfg["sim"]["max_speed"])
    weights = cfg["detector"]["weights"]
    if weights is not None:
        check_readable_file(("detector", "weights"), weights)


RANGES: tuple[tuple[str, str], ...] = (
    ("dataset", "distance_m"), ("dataset", "altitude_m"), ("dataset", "occluded_visible"),
    ("env", "distance_range"), ("env", "legs"), ("env", "leg_length"), ("env", "pause_range"),
    ("pd_search", "leg_length"), ("pd_search", "heading_deg"), ("pd_search", "kp_range"),
    ("pd_search", "kd_range"),
)
"""The schema's [low, high] pairs, each drawn from or searched over. Its other pairs are one
value per axis (pd.kp, pd.kd, td3.caps_sigma) or two weights (reward.dense_weights,
change_weights, privileged_weights);
tests/test_config.py fails on a pair that is in neither list."""


def check_cross_references(cfg: Mapping[str, Any]) -> None:
    """The rules between keys: names that must exist, ranges that must be ordered, settings
    that need one another. Each group below names the key it refuses and the values."""
    check_results(cfg["results"])
    check_names(cfg)
    check_ranges(cfg)
    check_clocks(cfg)
    check_vehicle(cfg["vehicle"])
    check_camera_reach(cfg)
    check_px4(cfg)
    check_dataset_split(cfg["dataset"])
    check_detector(cfg["detector"])
    check_tracker(cfg["tracker"])
    check_pd_search(cfg)
    check_td3(cfg)
    check_reward(cfg)
    check_device(cfg)


# The published run's folder: rule publish alone writes there, from a run's own folder.
PUBLISHED = "paper/results"


def check_results(results: str) -> None:
    """A run's folder is neither the published run's nor inside it, nor the repository's."""
    parts = [p for p in results.split("/") if p not in ("", ".")]
    if not parts or "/".join(parts) == PUBLISHED.split("/")[0] or \
            "/".join(parts).startswith(PUBLISHED):
        raise _err(["results"], f"{results!r} is not a folder a run may write: "
                   f"{PUBLISHED} is the published run's, which only `snakemake publish` writes")


def check_names(cfg: Mapping[str, Any]) -> None:
    """Trajectories, videos and perceptions named by one key must be those of another."""
    for key in ("evaluate", "heldout"):
        for i, name in enumerate(cfg[key]):
            if name not in cfg["trajectories"]:
                known = ", ".join(sorted(cfg["trajectories"]))
                raise _err((key, i), f"unknown trajectory {name!r} (known: {known})")
    for i, name in enumerate(cfg["report"]["videos"] or ()):
        if name not in cfg["evaluate"]:
            raise _err(("report", "videos", i),
                       f"{name!r} is not in 'evaluate'; a video replays the rollouts of an "
                       "evaluated trajectory")
    for i, name in enumerate(cfg["heldout"]):
        if name in cfg["evaluate"]:
            raise _err(("heldout", i),
                       f"{name!r} is also in 'evaluate'; a held-out trajectory is one nothing "
                       "was tuned or evaluated on")
    if set(cfg["ablation"]["perceptions"]) <= {cfg["perception"]}:
        raise _err(("ablation", "perceptions"),
                   f"{cfg['ablation']['perceptions']} holds no perception but the study's own "
                   f"({cfg['perception']!r}), so the ablation would compare it with nothing; "
                   "add another of oracle, yolo, yolo_raw")


def check_ranges(cfg: Mapping[str, Any]) -> None:
    """Every [low, high] pair of `RANGES` ordered (equal ends: a fixed value)."""
    for section, key in RANGES:
        low, high = cfg[section][key]
        if low > high:
            raise _err((section, key), f"[{low}, {high}] is not a [low, high] range "
                                       f"({low} > {high})")


def check_clocks(cfg: Mapping[str, Any]) -> None:
    """The loop's clocks nest: a control period is a whole number of log periods, each a whole
    number of physics steps (the flight logs every `physics_steps_per_log` steps and acts every
    `physics_steps_per_control`), and PX4's position loop runs every whole number of steps."""
    sim = cfg["sim"]
    hz = sim["physics_hz"]
    for key in ("control_period_s", "log_period_s"):
        steps = sim[key] * hz
        if not math.isclose(steps, round(steps), abs_tol=1e-9):
            raise _err(("sim", key), f"{sim[key]} s is not a whole number of physics steps at "
                                     f"{hz} Hz ({steps:.4g} steps)")
    control, log = round(sim["control_period_s"] * hz), round(sim["log_period_s"] * hz)
    if control % log:
        raise _err(("sim", "control_period_s"),
                   f"{sim['control_period_s']} s is not a whole number of log periods "
                   f"(sim/log_period_s {sim['log_period_s']} s): {control} physics steps against "
                   f"{log}")
    pos_rate = cfg["px4"]["pos_rate_hz"]
    decimation = hz / pos_rate
    if not math.isclose(decimation, round(decimation), abs_tol=1e-9):
        raise _err(("px4", "pos_rate_hz"), f"{pos_rate} Hz does not divide the physics rate "
                                           f"(sim/physics_hz {hz} Hz)")


def check_vehicle(veh: Mapping[str, Any]) -> None:
    """A segment accelerates, cruises and brakes: the two ramps must leave time to cruise."""
    if 2 * veh["accel_s"] >= veh["segment_s"]:
        raise _err(("vehicle", "accel_s"),
                   f"{veh['accel_s']} leaves no constant-speed phase in a {veh['segment_s']} s "
                   "segment (needs 2*accel_s < segment_s)")


def check_camera_reach(cfg: Mapping[str, Any]) -> None:
    """The camera's clip planes in order, and every distance at which a car is followed, placed
    or photographed nearer than the far plane: beyond it the car is not drawn at all."""
    cam = cfg["camera"]
    if cam["near"] >= cam["far"]:
        raise _err(("camera", "near"), f"{cam['near']} m is not nearer than camera/far "
                                       f"({cam['far']} m)")
    reaches = {("sim", "desired_distance"): cfg["sim"]["desired_distance"],
               ("env", "distance_range", 1): cfg["env"]["distance_range"][1],
               ("dataset", "distance_m", 1): cfg["dataset"]["distance_m"][1]}
    for path, distance in reaches.items():
        if distance >= cam["far"]:
            raise _err(path, f"a car {distance} m away is beyond the camera's far plane "
                             f"(camera/far {cam['far']} m), so it is never drawn")


def check_px4(cfg: Mapping[str, Any]) -> None:
    """PX4's thrust limits in order, with hover thrust left under the horizontal margin, and a
    velocity limit the speed command never exceeds."""
    px4 = cfg["px4"]
    low, hover, high = px4["MPC_THR_MIN"], px4["MPC_THR_HOVER"], px4["MPC_THR_MAX"]
    if not low <= hover <= high:
        raise _err(("px4", "MPC_THR_HOVER"),
                   f"{hover} is not within [MPC_THR_MIN, MPC_THR_MAX] = [{low}, {high}]")
    margin = px4["MPC_THR_XY_MARG"]
    ceiling = math.sqrt(max(high**2 - margin**2, 0.0))
    if ceiling < hover:
        raise _err(("px4", "MPC_THR_XY_MARG"),
                   f"{margin} kept for horizontal control caps the vertical thrust at "
                   f"sqrt(MPC_THR_MAX^2 - MPC_THR_XY_MARG^2) = {ceiling:.3g}, below "
                   f"MPC_THR_HOVER ({hover}): the drone could not hold its altitude")
    if cfg["sim"]["max_speed"] > px4["MPC_XY_VEL_MAX"]:
        raise _err(("sim", "max_speed"),
                   f"{cfg['sim']['max_speed']} m/s is above px4/MPC_XY_VEL_MAX "
                   f"({px4['MPC_XY_VEL_MAX']} m/s), where the cascade clips every setpoint")


def dataset_split(params: Mapping[str, Any]) -> tuple[int, int]:
    """(train, val) image counts of the dataset, by the arithmetic of
    `vtd3.perception.dataset.scenario_plan` (tests/test_config.py compares the two): three car
    scenarios in equal shares and the empty frames, each split on its own, at least one of each
    scenario of two or more images into val."""
    images = params["images"]
    n_empty = round(params["empty_fraction"] * images)
    n_car = images - n_empty
    counts = [n_car // 3 + (i < n_car % 3) for i in range(3)] + [n_empty]
    val = sum(max(1, round(params["val_fraction"] * n)) if n > 1 else 0 for n in counts)
    return images - val, val


def check_dataset_split(params: Mapping[str, Any]) -> None:
    """The detector needs an image to train on and one to validate on."""
    train, val = dataset_split(params)
    if min(train, val) < 1:
        raise _err(("dataset", "val_fraction"),
                   f"{params['val_fraction']} of {params['images']} images leaves {train} to "
                   f"train on and {val} to validate on; each split needs one at least")


def check_detector(det: Mapping[str, Any]) -> None:
    """Settings ultralytics would silently change: a warm-up it cuts, a batch above the nominal
    batch (it then scales the weight decay up by batch / nbs), and fp32 as torch's only
    precision. (A close_mosaic at or above epochs is honoured: no epoch uses mosaic.)"""
    if det["runtime"] == "torch" and det["precision"] != "fp32":
        raise _err(("detector", "precision"),
                   f"{det['precision']!r} needs an exported model; detector.runtime torch runs "
                   "best.pt in fp32 on the configured device (use openvino or onnx on a CPU)")
    if det["warmup_epochs"] > det["epochs"] - 1:
        raise _err(("detector", "warmup_epochs"),
                   f"{det['warmup_epochs']} with detector/epochs {det['epochs']}: ultralytics "
                   f"warms up for at most epochs - 1 ({det['epochs'] - 1}), leaving the last "
                   "epoch to regular training")
    if det["batch"] > det["nbs"]:
        raise _err(("detector", "batch"),
                   f"{det['batch']} is above detector/nbs ({det['nbs']}): ultralytics would take "
                   f"one step a batch and scale the weight decay by batch / nbs "
                   f"({det['batch'] / det['nbs']:.3g})")


def check_tracker(trk: Mapping[str, Any]) -> None:
    """BoT-SORT's thresholds in order: its second association takes the scores between the low
    and the high threshold, and it starts new tracks only from first-association (high)
    detections, so a new-track threshold below the high one would do nothing."""
    low, high = trk["track_low_thresh"], trk["track_high_thresh"]
    if low > high:
        raise _err(("tracker", "track_low_thresh"),
                   f"{low} is above tracker/track_high_thresh ({high})")
    if trk["new_track_thresh"] < high:
        raise _err(("tracker", "new_track_thresh"),
                   f"{trk['new_track_thresh']} is below tracker/track_high_thresh ({high}), "
                   "under which no detection can start a track")


def check_pd_search(cfg: Mapping[str, Any]) -> None:
    """The search's ranges hold the hand gains, which it tries first so that it never returns
    worse gains than them."""
    search = cfg["pd_search"]
    for axis, name in enumerate(("x", "y")):
        for gain in ("kp", "kd"):
            low, high = search[f"{gain}_range"]
            hand = cfg["pd"][gain][axis]
            if not low <= hand <= high:
                raise _err(("pd_search", f"{gain}_range"),
                           f"[{low}, {high}] leaves out the hand {gain} of axis {name} ({hand}, "
                           f"pd/{gain}), which the search tries first so that it never returns "
                           "worse gains than the hand ones")


def check_td3(cfg: Mapping[str, Any]) -> None:
    """A training with steps, a minibatch the replay buffer can hold, an actor that sees the
    command it changes, a base command observed only where there is one, CAPS on the command
    only where its PD part can be read from the observation and a weight prices it, a spatial
    CAPS noise that can be found, and privileged critics whose relative velocity stays within
    its bounds."""
    td3 = cfg["td3"]
    if td3["random_steps"] + td3["noise_steps"] + td3["policy_steps"] < 1:
        raise _err(("td3",), "the three training stages add up to 0 steps")
    if td3["batch_size"] > td3["buffer_size"]:
        raise _err(("td3", "batch_size"), f"{td3['batch_size']} is above td3/buffer_size "
                                          f"({td3['buffer_size']}), the most the minibatch "
                                          "could draw from")
    if td3["action"] == "increment" and not td3["observe_command"]:
        raise _err(("td3", "action"), "increment changes the last command, so the actor must "
                                      "see it: set td3.observe_command: true")
    if td3["observe_base_command"] and td3["action"] != "residual":
        raise _err(("td3", "observe_base_command"),
                   f"observes the PD command a residual corrects, and td3.action "
                   f"{td3['action']} corrects none: set td3.action: residual")
    if td3["caps_on"] == "command":
        if not td3["observe_base_command"]:
            raise _err(("td3", "caps_on"),
                       "command smooths PD's command plus the correction, and reads PD's part "
                       "from the observation: set td3.observe_base_command: true")
        if td3["caps_temporal"] == 0:
            raise _err(("td3", "caps_on"),
                       "command chooses what CAPS' temporal term smooths, and "
                       "td3.caps_temporal 0 pays no temporal term")
    if td3["caps_spatial"] > 0 and td3["caps_sigma"] is None and (
            cfg["env"]["box"] != "projected" or cfg["env"]["box_noise"] != "detector"):
        raise _err(("td3", "caps_sigma"),
                   "null takes the spatial CAPS noise from the fitted detector box noise, which "
                   "needs env.box: projected and env.box_noise: detector; give the std of s1 "
                   "and s2 as a pair instead")
    if td3["privileged_critic"] and cfg["env"]["moving_fraction"] > 0:
        vehicle, longest = cfg["vehicle"], cfg["env"]["leg_length"][1]
        cruise = longest / (vehicle["segment_s"] - vehicle["accel_s"])
        max_speed = cfg["sim"]["max_speed"]
        if cruise > max_speed:
            raise _err(("td3", "privileged_critic"),
                       f"the critics see the car's velocity relative to the drone over "
                       f"sim.max_speed, within [-2, 2] for a car no faster than the drone, and "
                       f"env.leg_length's longest leg ({longest:g} m in a "
                       f"{vehicle['segment_s']:g} s segment) drives at {cruise:.3g} m/s, above "
                       f"sim.max_speed ({max_speed:g} m/s): shorten env.leg_length or set "
                       "td3.privileged_critic: false")


def check_reward(cfg: Mapping[str, Any]) -> None:
    """On target is nearer than far off, a change term only where a form pays one, and losing
    the car never pays."""
    rew, td3 = cfg["reward"], cfg["td3"]
    for key in ("near_s1", "near_s2"):
        if rew[key] >= rew["far_state"]:
            raise _err(("reward", key), f"{rew[key]} is not below reward/far_state "
                                        f"({rew['far_state']}): an axis would be on target and "
                                        "far off at once")
    if rew["form"] == "paper":
        for key, default in (("change_weights", None), ("change_of", "command")):
            if rew[key] != default:
                raise _err(("reward", key), f"{rew[key]!r} prices the change term of the dense "
                                            "and privileged forms, which reward.form paper "
                                            "does not pay")
        worst = -(rew["weights"][1] + rew["weights"][2]) * rew["unit"] / (1 - td3["gamma"])
        bound = "-(W2 + W3) v / (1 - gamma)"
        floor_note = ""
    else:
        floor, floor_text = change_floor(cfg)
        weights = ((rew["dense_weights"][1],) * 2 if rew["change_weights"] is None
                   else rew["change_weights"])
        weights_text = "2 Wc" if rew["change_weights"] is None else "(Wc_x + Wc_y)"
        if rew["form"] == "dense":
            error, error_text = rew["dense_weights"][0], "We"
        else:
            error = sum(rew["privileged_weights"]) * cfg["sim"]["desired_distance"]
            error_text = "(Wx + Wy) desired_distance"
        worst = -(error + sum(weights) * floor) / (1 - td3["gamma"])
        bound = f"-({error_text} + {weights_text} f) / (1 - gamma)"
        floor_note = (f" and reward.change_of {rew['change_of']}, whose change term costs at "
                      f"most f = {floor_text} = {floor:.4g} an axis")
    if rew["lost_target"] >= worst:
        raise _err(("reward", "lost_target"),
                   f"{rew['lost_target']} must be below {bound} = {worst:.4g} for reward.form "
                   f"{rew['form']}{floor_note}, or losing the car would pay")


def change_floor(cfg: Mapping[str, Any]) -> tuple[float, str]:
    """The most the change term of reward.change_of costs on one axis (its clip's square), and
    that bound as a formula: a change of command of at most 2 Max, or c = max_increment Max a
    step (td3.action: increment), over Max, squared over 8; a change of measured velocity of at
    most A dt, a second difference of at most 2 A dt, over dt^2, squared (A =
    reward.max_acceleration, dt = sim.log_period_s)."""
    rew, td3 = cfg["reward"], cfg["td3"]
    if rew["change_of"] == "command":
        if td3["action"] == "increment":
            return min(td3["max_increment"], 2.0) ** 2 / 8, "max_increment^2 / 8"
        return 0.5, "2^2 / 8"
    A, dt = rew["max_acceleration"], cfg["sim"]["log_period_s"]
    if rew["change_of"] == "velocity":
        return (A * dt) ** 2, "(max_acceleration log_period_s)^2"
    return (2 * A / dt) ** 2, "(2 max_acceleration / log_period_s)^2"
