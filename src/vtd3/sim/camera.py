"""The drone's camera: RGB and segmentation frames rendered by PyBullet's TinyRenderer.

Gimbal mount (default): the camera keeps a fixed heading along world +y and a fixed pitch,
whatever the airframe's roll and pitch, like a stabilised gimbal. Body mount: the camera turns
with the airframe (a nose camera pitched by `pitch_deg`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import pybullet as p

from vtd3.config import CameraParams
from vtd3.sim.quadrotor import DroneState


@dataclass(frozen=True)
class Lighting:
    """TinyRenderer light; the dataset varies it, the closed loop uses the default."""

    direction: tuple[float, float, float] = (0.4, -0.6, 1.0)
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ambient: float = 0.6
    diffuse: float = 0.5
    specular: float = 0.05


@dataclass(frozen=True)
class Frame:
    rgb: np.ndarray  # (H, W, 3) uint8
    seg: np.ndarray  # (H, W) int32 object unique ids, -1 for background


@dataclass(frozen=True)
class Box:
    """Axis-aligned box in pixels, x2/y2 exclusive."""

    x1: float
    y1: float
    x2: float
    y2: float

    @property
    def center_x(self) -> float:
        return 0.5 * (self.x1 + self.x2)

    @property
    def area(self) -> float:
        return (self.x2 - self.x1) * (self.y2 - self.y1)


def mask_box(seg: np.ndarray, uid: int) -> tuple[Box | None, int]:
    """Box of the pixels of object `uid` and their count; (None, 0) when none is visible."""
    mask = seg == uid
    cols = np.flatnonzero(mask.any(axis=0))
    if cols.size == 0:
        return None, 0
    rows = np.flatnonzero(mask.any(axis=1))
    box = Box(float(cols[0]), float(rows[0]), float(cols[-1] + 1), float(rows[-1] + 1))
    return box, int(np.count_nonzero(mask[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]))


class Camera:
    def __init__(self, client: int, params: CameraParams) -> None:
        self.client = client
        self.params = params
        self.width, self.height = params.width, params.height
        aspect = params.width / params.height
        self.vfov_deg = math.degrees(
            2 * math.atan(math.tan(math.radians(params.hfov_deg) / 2) / aspect)
        )
        # Focal length in pixels: a lateral offset dx at range d moves the box by f*dx/d pixels.
        self.focal_px = (params.width / 2) / math.tan(math.radians(params.hfov_deg) / 2)
        self._proj = p.computeProjectionMatrixFOV(
            self.vfov_deg, aspect, params.near, params.far, physicsClientId=client
        )
        pitch = math.radians(params.pitch_deg)
        # Camera axes in the mount frame (forward = mount +y for gimbal, body +x for body mount).
        self._pitch = (math.cos(pitch), math.sin(pitch))

    def axes(self, state: DroneState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eye position, forward and up unit vectors in the world."""
        c, s = self._pitch
        if self.params.mount == "gimbal":
            forward = np.array([0.0, c, s])
            up = np.array([0.0, -s, c])
            ahead = np.array([0.0, 1.0, 0.0])
        else:
            R = np.array(state.rotation)
            forward = R @ np.array([c, 0.0, s])
            up = R @ np.array([-s, 0.0, c])
            ahead = R[:, 0]
        eye = np.array(state.position) + self.params.forward_offset * ahead
        return eye, forward, up

    def project(self, points: np.ndarray, state: DroneState) -> Box | None:
        """The pixel box of world `points` (N, 3) seen from `state`, in whole pixels and clipped
        to the image as the rasteriser draws them; None when a point is behind the near plane or the
        box has no pixel inside the image.

        The pinhole of `render`'s OpenGL projection: u = W/2 + f x_c / z_c, v = H/2 - f y_c / z_c
        with f = focal_px on both axes (the vertical field of view follows from the aspect).
        """
        eye, forward, up = self.axes(state)
        right = np.cross(forward, up)
        rel = np.asarray(points, dtype=float) - eye
        depth = rel @ forward
        if np.any(depth <= self.params.near):
            return None
        u = self.width / 2 + self.focal_px * (rel @ right) / depth
        v = self.height / 2 - self.focal_px * (rel @ up) / depth
        if u.min() < 0 or u.max() > self.width or v.min() < 0 or v.max() > self.height:
            # Cut by the image edge: what is drawn is the car's outline inside the frame, so
            # clip its convex hull to the image and take the box of what is left.
            hull = cv2.convexHull(np.stack([u, v], axis=1).astype(np.float32))
            frame = np.array([[0, 0], [self.width, 0], [self.width, self.height],
                              [0, self.height]], np.float32)
            area, clipped = cv2.intersectConvexConvex(hull, frame)
            if area <= 0.0 or clipped is None:
                return None
            u, v = clipped[:, 0, 0], clipped[:, 0, 1]
        # TinyRenderer's pixel grid sits half a pixel right of and above the pinhole's: over
        # placements 30-80 m ahead its mask boxes span [ceil(u_min), ceil(u_max)) in columns
        # and [floor(v_min), floor(v_max)) in rows (tests/test_projected.py holds the error).
        x1, x2 = max(math.ceil(u.min()), 0), min(math.ceil(u.max()), self.width)
        y1, y2 = max(math.floor(v.min()), 0), min(math.floor(v.max()), self.height)
        if x2 <= x1 or y2 <= y1:
            return None
        return Box(float(x1), float(y1), float(x2), float(y2))

    def render(
        self, state: DroneState, lighting: Lighting | None = None, segmentation_only: bool = False,
        segmentation: bool = True,
    ) -> Frame:
        """What the camera sees from `state`. With `segmentation` False TinyRenderer skips the
        segmentation buffer (ER_NO_SEGMENTATION_MASK; same RGB pixels, benchmarks/
        bench_control_step.py measures the saving) and `seg` is empty: for a perception that
        reads only the RGB image, where nothing else reads the mask either."""
        eye, forward, up = self.axes(state)
        view = p.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist(),
                                   physicsClientId=self.client)
        light = lighting or Lighting()
        _, _, rgba, _, seg = p.getCameraImage(
            self.width,
            self.height,
            view,
            self._proj,
            lightDirection=list(light.direction),
            lightColor=list(light.color),
            lightAmbientCoeff=light.ambient,
            lightDiffuseCoeff=light.diffuse,
            lightSpecularCoeff=light.specular,
            shadow=int(self.params.shadows),
            renderer=p.ER_TINY_RENDERER,
            flags=0 if segmentation or segmentation_only else p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client,
        )
        seg = (np.asarray(seg, dtype=np.int32).reshape(self.height, self.width)
               if segmentation or segmentation_only else np.empty((0, 0), np.int32))
        if segmentation_only:
            return Frame(rgb=np.empty((0, 0, 3), np.uint8), seg=seg)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[..., :3]
        return Frame(rgb=np.ascontiguousarray(rgb), seg=seg)
