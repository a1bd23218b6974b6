"""Ground-truth perception: the box of the car's visible pixels in the segmentation mask.

It stands in for YOLOv8 + BoT-SORT in tests and ablations; a wall that hides the car hides it
from the oracle too, because the mask only holds visible pixels.
"""

from __future__ import annotations

from vtd3.perception.base import Detection
from vtd3.sim.camera import Frame, mask_box


class OraclePerception:
    renders = True
    reads_segmentation = True  # the box of the car's visible pixels

    def __init__(self, target_uid: int, min_pixels: int = 4) -> None:
        self.target_uid = target_uid
        self.min_pixels = min_pixels

    def reset(self) -> None:
        """Stateless."""

    def observe(self, frame: Frame) -> Detection | None:
        box, pixels = mask_box(frame.seg, self.target_uid)
        if box is None or pixels < self.min_pixels:
            return None
        return Detection(box=box, confidence=1.0, track_id=1)
