"""The rendered vehicle dataset of paper Section 4.1.1, in YOLO layout.

The paper collected 400 images of the car in its simulator and labelled them by hand (Labelme).
Here the same PyBullet world and drone camera that fly the closed loop render them, and each label
is the box of the car's visible pixels in the segmentation mask, so labels are exact and an
occluded car is labelled by the part a detector can actually see.

Three scenarios in equal shares, as in the paper's Fig. 7:

- ``unoccluded``: the whole car is visible (half of them with a wall standing behind the car, so
  that walls in view do not come to mean "car" to the detector);
- ``front_occluded`` / ``rear_occluded``: a wall stands between the camera and the car, its edge
  on the car's middle, hiding the front (rear) half; the visible share is checked by rendering;

plus a few frames with no car at all (``empty``, an empty label file). Every image draws the
light (direction, colour, ambient, diffuse, specular), the car's colour, the distance, the
altitude, the heading and the place of the car across the frame from one seeded generator.

Layout: ``images/{train,val}/NNNN.png``, ``labels/{train,val}/NNNN.txt``, ``data.yaml``,
``index.csv`` (one row per image: split, scenario, geometry, visible fraction, box).
"""

from __future__ import annotations

import colorsys
import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pybullet as p
import yaml
from tqdm import tqdm

from vtd3.config import Config, DatasetParams, Wall
from vtd3.jobs import atomic_path
from vtd3.sim.camera import Box, Lighting, mask_box
from vtd3.sim.flight import level_state
from vtd3.sim.quadrotor import DroneState
from vtd3.sim.trajectories import CarPose
from vtd3.sim.world import World

SCENARIOS = ("unoccluded", "front_occluded", "rear_occluded")
EMPTY = "empty"
CLASS_NAMES = {0: "car"}
INDEX_COLUMNS = ["image", "split", "scenario", "distance_m", "altitude_m", "heading_deg",
                 "visible_fraction", "bbox_x1", "bbox_y1", "bbox_x2", "bbox_y2"]
# The occluder: the closed loop's wall (8 m x 5 m, paper Section 4.3.1), moved around per image.
OCCLUDER = Wall(x=0.0, y=0.0, width=8.0, height=5.0, thickness=0.3)
HIDDEN = (0.0, 0.0, -100.0)  # where the occluder waits, out of every view
MIN_PIXELS = 20  # smallest visible car accepted (a ~12 x 5 px car at 80 m has ~60)
MAX_TRIES = 200


@dataclass(frozen=True)
class Shot:
    """One image's scene: where the camera and the car are, what hides it, how it is lit."""

    scenario: str
    eye: np.ndarray  # drone position (m)
    car: CarPose
    car_rgb: tuple[float, float, float]
    lighting: Lighting
    wall_xy: tuple[float, float] | None  # occluder centre, None when out of sight
    wall_yaw: float
    wall_rgb: tuple[float, float, float]
    distance_m: float
    heading_deg: float  # car heading relative to the camera's forward axis: 0 drives away


@dataclass(frozen=True)
class Rendered:
    rgb: np.ndarray
    box: Box | None
    visible_fraction: float


class DatasetRenderer:
    """Draws shots, renders them in one world, and checks each against its scenario."""

    def __init__(self, cfg: Config, rng: np.random.Generator) -> None:
        self.cfg, self.params, self.rng = cfg, cfg.dataset, rng
        self.world = World(cfg.drone, cfg.vehicle, cfg.camera, (OCCLUDER,), cfg.sim.physics_hz)
        self.wall = self.world.walls[0]
        self.camera = self.world.camera
        self.yaw = math.radians(cfg.px4.yaw_sp_deg)

    def close(self) -> None:
        self.world.close()

    # -- drawing -------------------------------------------------------------------------------

    def _axes(self, eye: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Horizontal forward and right unit vectors of the camera at `eye` (level drone)."""
        _, forward, _ = self.camera.axes(self._state(eye))
        fwd = forward[:2] / np.linalg.norm(forward[:2])
        return fwd, np.array([fwd[1], -fwd[0]])

    def _state(self, eye: np.ndarray) -> DroneState:
        return level_state(eye, self.yaw)

    def _lighting(self) -> Lighting:
        rng = self.rng
        azimuth, elevation = rng.uniform(-math.pi, math.pi), math.radians(rng.uniform(20, 85))
        direction = (math.cos(elevation) * math.cos(azimuth),
                     math.cos(elevation) * math.sin(azimuth), math.sin(elevation))
        color = tuple(float(c) for c in 1.0 - rng.uniform(0.0, 0.3, size=3))
        return Lighting(direction=direction, color=color, ambient=float(rng.uniform(0.3, 0.8)),
                        diffuse=float(rng.uniform(0.2, 0.8)), specular=float(rng.uniform(0, 0.3)))

    def _car_rgb(self) -> tuple[float, float, float]:
        """Any hue; grey, white and black cars included (saturation and value drawn too)."""
        hsv = (self.rng.uniform(), self.rng.uniform(0.0, 1.0), self.rng.uniform(0.2, 1.0))
        return tuple(float(c) for c in colorsys.hsv_to_rgb(*hsv))

    def _wall_rgb(self) -> tuple[float, float, float]:
        grey = self.rng.uniform(0.35, 0.75)
        return tuple(float(np.clip(grey + t, 0, 1)) for t in self.rng.uniform(-0.05, 0.05, 3))

    def _in_frame_vertically(self, eye_z: float, depth: float, half_depth: float) -> bool:
        """Pinhole check that the car's top (far side) and bottom (near side) rows are in the
        image, before spending a render on it; the rendered mask has the last word."""
        v = self.cfg.vehicle
        f, pitch = self.camera.focal_px, math.radians(self.cfg.camera.pitch_deg)
        near, far = depth - half_depth, depth + half_depth
        if near <= 1.0:
            return False
        row_bottom = self.camera.height / 2 + f * math.tan(math.atan2(eye_z, near) + pitch)
        row_top = self.camera.height / 2 + f * math.tan(math.atan2(eye_z - v.height, far) + pitch)
        return row_top > 2 and row_bottom < self.camera.height - 2

    def draw(self, scenario: str) -> Shot:
        """A random shot of `scenario`; geometry that cannot work is drawn again."""
        prm, rng, v = self.params, self.rng, self.cfg.vehicle
        for _ in range(MAX_TRIES):
            eye = np.array([rng.uniform(40, 160), rng.uniform(10, 100),
                            rng.uniform(*prm.altitude_m)])
            fwd, right = self._axes(eye)
            distance = rng.uniform(*prm.distance_m)
            half_w = self.camera.width / 2
            column = rng.uniform(0.08, 0.92) * self.camera.width  # place in the frame
            bearing = math.atan((column - half_w) / self.camera.focal_px)
            depth, lateral = distance * math.cos(bearing), distance * math.sin(bearing)
            sight = math.atan2(fwd[1], fwd[0]) - bearing  # world direction camera -> car
            if scenario == "unoccluded":
                heading = rng.uniform(-math.pi, math.pi)
            else:  # side-on enough that a vertical wall edge splits front from rear
                heading = (sight + rng.choice([-1, 1]) * math.pi / 2
                           + math.radians(rng.uniform(-50, 50)))
            rel = heading - math.atan2(fwd[1], fwd[0])
            half_depth = abs(v.length / 2 * math.cos(rel)) + abs(v.width / 2 * math.sin(rel))
            if not self._in_frame_vertically(eye[2], depth, half_depth):
                continue
            centre = eye[:2] + depth * fwd + lateral * right
            car = CarPose(float(centre[0]), float(centre[1]), heading, 0.0)
            if scenario == EMPTY:  # the car waits behind the camera
                back = eye[:2] - 50 * fwd
                car = CarPose(float(back[0]), float(back[1]), heading, 0.0)
            wall = self._wall(scenario, eye, fwd, right, depth, lateral, half_depth, heading)
            if wall is False:
                continue
            return Shot(
                scenario=scenario, eye=eye, car=car, car_rgb=self._car_rgb(),
                lighting=self._lighting(), wall_xy=wall,
                wall_yaw=math.atan2(fwd[1], fwd[0]) - math.pi / 2, wall_rgb=self._wall_rgb(),
                distance_m=math.nan if scenario == EMPTY else float(distance),
                heading_deg=math.nan if scenario == EMPTY
                else float(np.degrees((rel + math.pi) % (2 * math.pi) - math.pi)),
            )
        raise RuntimeError(f"no {scenario} shot fits the frame in {MAX_TRIES} draws with "
                           f"dataset distance_m={prm.distance_m}, altitude_m={prm.altitude_m}")

    def _wall(self, scenario: str, eye: np.ndarray, fwd: np.ndarray, right: np.ndarray,
              depth: float, lateral: float, half_depth: float,
              heading: float) -> tuple[float, float] | None | bool:
        """Occluder centre (x, y) for the scenario, None for no wall in view, False when the
        drawn geometry leaves no room for one."""
        rng = self.rng
        to_world = lambda d, lat: (float(eye[0] + d * fwd[0] + lat * right[0]),  # noqa: E731
                                   float(eye[1] + d * fwd[1] + lat * right[1]))
        if scenario in (EMPTY, "unoccluded"):
            if rng.uniform() < 0.5:
                return None
            if scenario == EMPTY:
                d = rng.uniform(10, 60)
                return to_world(d, d * rng.uniform(-0.5, 0.5))
            return to_world(depth + half_depth + rng.uniform(2, 15), lateral + rng.uniform(-8, 8))
        # Between camera and car, near enough to the car that its 5 m top hides the car's roof:
        # the sight line to the roof's near edge passes the wall at height z - (z - h) d_w / d_n.
        z, h, top = eye[2], self.cfg.vehicle.height, 0.95 * OCCLUDER.height
        near = depth - half_depth
        d_max = near - 0.5 - OCCLUDER.thickness
        d_min = max(1.0, near * (z - top) / (z - h)) if z > top else 1.0
        if d_min >= d_max:
            return False
        d_wall = rng.uniform(d_min, min(d_max, d_min + 4.0))
        # The edge on the sight line through a point of the car's axis near its middle.
        axis = np.array([math.cos(heading), math.sin(heading)])
        along_fwd, along_right = float(axis @ fwd), float(axis @ right)

        def edge_lateral(s: float) -> float:  # lateral on the wall plane of the car point at s
            d, lat = depth + s * along_fwd, lateral + s * along_right
            return lat * d_wall / d

        length = self.cfg.vehicle.length
        edge = edge_lateral(length * rng.uniform(-0.15, 0.15))
        front_side = math.copysign(1.0, edge_lateral(length / 2) - edge)
        side = front_side if scenario == "front_occluded" else -front_side
        return to_world(d_wall, edge + side * OCCLUDER.width / 2)

    # -- rendering -----------------------------------------------------------------------------

    def _place(self, shot: Shot, wall: bool) -> None:
        vehicle = self.world.vehicle
        vehicle.place(shot.car)
        vehicle.set_color(shot.car_rgb)
        if wall and shot.wall_xy is not None:
            pos = [*shot.wall_xy, OCCLUDER.height / 2]
            orn = p.getQuaternionFromEuler([0, 0, shot.wall_yaw])
            p.changeVisualShape(self.wall, -1, rgbaColor=[*shot.wall_rgb, 1.0],
                                physicsClientId=self.world.client)
        else:
            pos, orn = list(HIDDEN), [0, 0, 0, 1]
        p.resetBasePositionAndOrientation(self.wall, pos, orn, physicsClientId=self.world.client)

    def render(self, shot: Shot) -> Rendered | None:
        """Render the shot, or None when it breaks its scenario (car cut by the frame edge, too
        small, or hidden by more or less than the scenario allows)."""
        uid, state = self.world.vehicle.uid, self._state(shot.eye)
        W, H = self.camera.width, self.camera.height
        self._place(shot, wall=False)
        if shot.scenario == EMPTY:
            total = 0
        else:
            full = self.camera.render(state, segmentation_only=True)
            box, total = mask_box(full.seg, uid)
            inside = box is not None and box.x1 > 0 and box.y1 > 0 and box.x2 < W and box.y2 < H
            if not inside or total < MIN_PIXELS:
                return None
        self._place(shot, wall=True)
        frame = self.camera.render(state, lighting=shot.lighting)
        box, pixels = mask_box(frame.seg, uid)
        visible = pixels / total if total else 0.0
        if shot.scenario == EMPTY:
            ok = box is None
        elif shot.scenario == "unoccluded":
            ok = visible >= 0.999
        else:
            low, high = self.params.occluded_visible
            ok = low <= visible <= high and pixels >= MIN_PIXELS
        return Rendered(frame.rgb, box, visible) if ok else None

    def shot(self, scenario: str) -> tuple[Shot, Rendered]:
        for _ in range(MAX_TRIES):
            shot = self.draw(scenario)
            rendered = self.render(shot)
            if rendered is not None:
                return shot, rendered
        raise RuntimeError(f"no {scenario} image passed its checks in {MAX_TRIES} renders "
                           f"(dataset occluded_visible={self.params.occluded_visible})")


def scenario_plan(params: DatasetParams, rng: np.random.Generator) -> tuple[list[str], list[str]]:
    """Scenario and split of every image: the three scenarios in equal shares (the remainder to
    the first ones), `empty_fraction` frames with no car, and a split stratified by scenario so
    that the validation set holds every scenario in the same proportion."""
    n_empty = round(params.empty_fraction * params.images)
    n_car = params.images - n_empty
    counts = {s: n_car // 3 + (i < n_car % 3) for i, s in enumerate(SCENARIOS)}
    counts[EMPTY] = n_empty
    scenarios = [s for s, n in counts.items() for _ in range(n)]
    order = rng.permutation(len(scenarios))
    scenarios = [scenarios[i] for i in order]
    splits = ["train"] * len(scenarios)
    for name, n in counts.items():
        if n == 0:
            continue
        members = [i for i, s in enumerate(scenarios) if s == name]
        n_val = max(1, round(params.val_fraction * n)) if n > 1 else 0
        for i in rng.choice(members, size=n_val, replace=False):
            splits[i] = "val"
    return scenarios, splits


def yolo_label(box: Box | None, width: int, height: int) -> str:
    """One YOLO label line (class cx cy w h, normalised) or "" for no car."""
    if box is None:
        return ""
    cx, cy = (box.x1 + box.x2) / 2 / width, (box.y1 + box.y2) / 2 / height
    w, h = (box.x2 - box.x1) / width, (box.y2 - box.y1) / height
    return f"0 {cx:.6f} {cy:.6f} {w:.6f} {h:.6f}\n"


def render_dataset(cfg: Config, out_dir: str | os.PathLike[str],
                   progress: bool = True) -> pd.DataFrame:
    """Render the dataset into `out_dir` and return its index.

    Images and labels are written into a staging folder that replaces `out_dir/images` and
    `out_dir/labels` only once every image is done; `index.csv` and `data.yaml` come last.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for stale in out.glob(".staging*"):  # left by a killed run
        shutil.rmtree(stale, ignore_errors=True)
    stage = out / f".staging{os.getpid()}"
    rng = np.random.default_rng(cfg.dataset.seed)
    scenarios, splits = scenario_plan(cfg.dataset, rng)
    W, H = cfg.camera.width, cfg.camera.height
    rows = []
    renderer = DatasetRenderer(cfg, rng)
    try:
        for split in ("train", "val"):
            (stage / "images" / split).mkdir(parents=True)
            (stage / "labels" / split).mkdir(parents=True)
        plan = list(zip(scenarios, splits, strict=True))
        for i, (scenario, split) in enumerate(tqdm(plan, desc="dataset", disable=not progress)):
            shot, rendered = renderer.shot(scenario)
            image = f"images/{split}/{i:04d}.png"
            if not cv2.imwrite(str(stage / image), rendered.rgb[..., ::-1]):
                raise OSError(f"could not write {stage / image}")
            (stage / "labels" / split / f"{i:04d}.txt").write_text(yolo_label(rendered.box, W, H))
            box = rendered.box
            rows.append([image, split, scenario, round(shot.distance_m, 3), round(shot.eye[2], 3),
                         round(shot.heading_deg, 2), round(rendered.visible_fraction, 4),
                         *((box.x1, box.y1, box.x2, box.y2) if box else (math.nan,) * 4)])
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    finally:
        renderer.close()
    for sub in ("images", "labels"):
        shutil.rmtree(out / sub, ignore_errors=True)
        os.replace(stage / sub, out / sub)
    stage.rmdir()
    index = pd.DataFrame(rows, columns=INDEX_COLUMNS)
    with atomic_path(out / "index.csv") as tmp:
        index.to_csv(tmp, index=False)
    write_data_yaml(out / "data.yaml")
    return index


def write_data_yaml(path: Path) -> None:
    """Ultralytics' dataset file. No `path:` key, so ultralytics resolves the splits relative to
    the file itself and the dataset folder can be moved."""
    with atomic_path(path) as tmp:
        tmp.write_text(yaml.safe_dump({"train": "images/train", "val": "images/val",
                                       "names": CLASS_NAMES}, sort_keys=False))


def read_label(path: str | os.PathLike[str], width: int, height: int) -> Box | None:
    """The box of a YOLO label file in pixels (None for an empty file): the inverse of
    `yolo_label`, used by the tests and the figures."""
    text = Path(path).read_text().split()
    if not text:
        return None
    cx, cy, w, h = (float(t) for t in text[1:5])
    return Box((cx - w / 2) * width, (cy - h / 2) * height, (cx + w / 2) * width,
               (cy + h / 2) * height)
