"""The training fast path: the car's box from geometry instead of rendering and YOLO.

The training environment has no walls, so the box of the car's visible pixels is the box of
its whole shape in the image. `ProjectedPerception` projects the car's part corners and wheel
rims (`sim/vehicle.car_points`) through the camera's pinhole (`Camera.project`): no frame is
rendered, which makes a training step cost its physics alone. Over placements 30-80 m ahead the
projected box is within a pixel of the segmentation-mask box (tests/test_projected.py).

With a `BoxNoise` model (fitted on the detector's validation errors, `perception/box_noise.py`)
every box gets one draw of YOLO's error, so the policy trains on boxes like those it flies on.
The model's misses are not drawn: in the rollouts BoT-SORT carries the track through a missed
detection, and a training episode ends on a loss, which would punish the policy for a miss it
cannot help. The rollouts keep rendering and YOLO.
"""

from __future__ import annotations

import math

import numpy as np

from vtd3.config import Config
from vtd3.perception.base import Detection
from vtd3.perception.box_noise import BoxNoise
from vtd3.sim.camera import Box, Frame
from vtd3.sim.flight import Flight
from vtd3.sim.vehicle import car_points, car_to_world

MIN_BOX_PX = 2.0  # a box narrower or lower than this is no car, as for the oracle's 4 pixels


class ProjectedPerception:
    """The projected (and optionally perturbed) box of the car in `flight`; needs no frame."""

    renders = False  # the env skips rendering for a perception that does not look at frames
    reads_segmentation = False

    def __init__(self, flight: Flight, noise: BoxNoise | None, rng: np.random.Generator) -> None:
        self.flight = flight
        self.noise = noise
        self.rng = rng
        self.points = car_points(flight.cfg.vehicle)

    def reset(self) -> None:
        """Stateless: the noise draws go on from the generator."""

    def true_box(self) -> Box | None:
        """The exact box of the car as the drone's camera sees it now (None out of view)."""
        car = self.flight.car_motion(self.flight.time)
        return self.flight.world.camera.project(car_to_world(self.points, car),
                                                self.flight.state())

    def observe(self, frame: Frame | None) -> Detection | None:
        box = self.true_box()
        if box is None:
            return None
        if self.noise is not None:
            box = self.noise.perturb(box, self.rng)
        if box.x2 - box.x1 < MIN_BOX_PX or box.y2 - box.y1 < MIN_BOX_PX:
            return None
        return Detection(box=box, confidence=1.0, track_id=1)


def state_noise_std(cfg: Config, noise: BoxNoise) -> tuple[float, float]:
    """The std of (s1, s2) that `noise` gives the box of a car seen from behind at the
    following distance (pinhole: width f W / d, height f H / d): the spatial CAPS noise."""
    focal = (cfg.camera.width / 2) / math.tan(math.radians(cfg.camera.hfov_deg) / 2)
    d = cfg.sim.desired_distance
    w, h = focal * cfg.vehicle.width / d, focal * cfg.vehicle.height / d
    centre = cfg.camera.width / 2
    return noise.state_std(Box(centre - w / 2, 0.0, centre + w / 2, h), x_des=centre)
