"""YOLOv8 detections without a tracker (`perception: yolo_raw`): the ablation of BoT-SORT.

The study's perception (`yolo`, tracker.py) runs the detector and then BoT-SORT with the target
lock. To measure what the tracker adds, this perception keeps the same detector and drops
everything the tracker does across frames: each frame's target is that frame's highest-confidence
box, or "no target" when no box reaches `min_confidence`. Nothing carries over from one frame to
the next: no Kalman filter smooths the box, no lost track bridges a missed frame, no lock keeps
the same car when another box scores higher. The detector has one class, the car
(dataset.CLASS_NAMES), so every box is a car box.

`min_confidence` is the tracker's `track_high_thresh` (make_perception): the score BoT-SORT asks
of a detection in its first association, so that both perceptions act on the same evidence and
differ by the tracker alone (its second association of weaker boxes, its filter, its memory).
"""

from __future__ import annotations

import numpy as np

from vtd3.perception.base import Detection
from vtd3.perception.tracker import Detector
from vtd3.sim.camera import Box, Frame

# The track id of a raw detection: no tracker gives it one (the rollout logs -1 for no target).
UNTRACKED = 0


class RawYoloPerception:
    """The detector's best box of each frame, behind the `Perception` protocol."""

    renders = True
    reads_segmentation = False  # YOLOv8 looks at the RGB image only

    def __init__(self, detector: Detector, min_confidence: float) -> None:
        if not 0 <= min_confidence <= 1:
            raise ValueError(f"min_confidence {min_confidence} is not a score in [0, 1]")
        self.detector, self.min_confidence = detector, min_confidence

    def reset(self) -> None:
        """Stateless: each frame is judged alone."""

    def observe(self, frame: Frame) -> Detection | None:
        found = self.detector(frame)
        scores = np.asarray(found.conf, dtype=float)
        if scores.size == 0:
            return None
        best = int(np.argmax(scores))
        if scores[best] < self.min_confidence:
            return None
        x1, y1, x2, y2 = (float(v) for v in np.asarray(found.xyxy)[best])
        return Detection(box=Box(x1, y1, x2, y2), confidence=float(scores[best]),
                         track_id=UNTRACKED)
