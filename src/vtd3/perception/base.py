"""The Perception interface between the camera and the tracking controllers.

The rollout (and the training environment) calls `observe` once per control step with the
rendered frame; it returns the target's box or None for "no target". Implementations:
`oracle` (the ground-truth box of the car's visible pixels), `yolo` (YOLOv8 + BoT-SORT),
`yolo_raw` (YOLOv8's best box of each frame, no tracker), and for training only `projected` (the
car's shape projected into the camera, no frame rendered).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from vtd3.sim.camera import Box, Frame

if TYPE_CHECKING:  # a type only: perception's face stays free of the physics
    from vtd3.sim.flight import Flight


@dataclass(frozen=True)
class Detection:
    """The target as perception reports it."""

    box: Box
    confidence: float
    track_id: int


class Perception(Protocol):
    renders: bool  # whether `observe` looks at the frame; the training env renders none if not
    # Whether `observe` reads the frame's segmentation mask; the training env renders none if not
    # (the rollout always does: its log's visible_fraction is counted in the mask).
    reads_segmentation: bool

    def reset(self) -> None:
        """Forget every track: called at the start of an episode."""

    def observe(self, frame: Frame | None) -> Detection | None:
        """The target in this frame (None when `renders` is False), or None when not seen."""


# What a rollout or the training env is given: a perception built for its own flight (the
# projected box and the oracle read the car from it).
PerceptionFactory = Callable[["Flight"], Perception]
