"""The Perception interface between the camera and the tracking controllers.

The rollout (and the training environment) calls `observe` once per control step with the
rendered frame; it returns the target's box or None for "no target". Implementations:
`oracle` (the ground-truth box of the car's visible pixels) and `yolo` (YOLOv8 + BoT-SORT).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from vtd3.sim.camera import Box, Frame


@dataclass(frozen=True)
class Detection:
    """The target as perception reports it."""

    box: Box
    confidence: float
    track_id: int


class Perception(Protocol):
    def reset(self) -> None:
        """Forget every track: called at the start of an episode."""

    def observe(self, frame: Frame) -> Detection | None:
        """The target in this frame, or None when it is not seen."""
