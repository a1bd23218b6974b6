"""YOLOv8 + BoT-SORT in the control loop (paper Sections 3.2 and 3.3): `perception: yolo`.

Every control step the detector runs on the rendered frame and ultralytics' own `BOTSORT`
updates its tracks with those boxes and the frame (for global motion compensation), exactly as
ultralytics' `model.track(persist=True)` wires it (ultralytics/trackers/track.py): one tracker
that lives for the whole episode, fed `result.boxes.cpu().numpy()` and the BGR image. The tracker
is built here rather than through `model.track` so that an episode can reset it, the settings
come from the validated config instead of a yaml file, and a test can feed it other boxes.
ReID is off, as in the paper; one frame is one control step, so `track_buffer` counts steps.
Global motion compensation (GMC, the paper's choice) runs on a frame shrunk by
`tracker.gmc_downscale`: at ultralytics' 2 it was most of BoT-SORT's time
(benchmarks/bench_perception.py prints it part by part).

Which track is the target (the paper follows a single car but does not say how it picks it):

1. Lock: with no target locked, the confirmed track with the highest score becomes the target.
2. Keep: while BoT-SORT outputs the locked id, that track is the target, whatever else is seen.
3. Lost: when the locked id is not output, perception reports "no target" (None) and the
   controller's lost-target behaviour applies. BoT-SORT keeps the lost track `track_buffer`
   steps and revives it under the same id if the car reappears where its Kalman filter expects
   it. If instead another confirmed track is output, the target is re-locked onto the one whose
   centre is nearest the target's last seen centre (an "id change", counted in `id_changes`).

The reported box is the tracker's (Kalman-filtered) box of the target; its confidence is the
score of the detection it was last matched with.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import cv2
import numpy as np

from vtd3.config import TrackerParams
from vtd3.perception.base import Detection
from vtd3.perception.detector import import_ultralytics, set_threads
from vtd3.sim.camera import Box, Frame

# A detector takes the rendered frame and returns ultralytics `Boxes` backed by numpy. The trained
# YOLOv8 looks at the RGB image only; the tests also feed BoT-SORT boxes from the mask.
Detector = Callable[[Frame], Any]


def tracker_args(params: TrackerParams) -> Any:
    """Ultralytics' botsort.yaml with the config's values on top and ReID off."""
    import_ultralytics()
    from ultralytics.utils import YAML, IterableSimpleNamespace
    from ultralytics.utils.checks import check_yaml

    settings = YAML.load(check_yaml("botsort.yaml"))
    settings.update(
        track_high_thresh=params.track_high_thresh, track_low_thresh=params.track_low_thresh,
        new_track_thresh=params.new_track_thresh, track_buffer=params.track_buffer,
        match_thresh=params.match_thresh, fuse_score=params.fuse_score,
        gmc_method=params.gmc_method, tracker_type="botsort", with_reid=False,
    )
    return IterableSimpleNamespace(**settings)


def boxes(rows: np.ndarray, shape: tuple[int, int]) -> Any:
    """Ultralytics `Boxes` from rows of (x1, y1, x2, y2, confidence, class) in pixels."""
    import_ultralytics()
    from ultralytics.engine.results import Boxes

    data = np.asarray(rows, dtype=np.float32).reshape(-1, 6)
    return Boxes(data, orig_shape=shape)


class YoloDetector:
    """The trained YOLOv8 as a `Detector`: one `predict` per frame at the training size, in fp32
    on torch `device` (vtd3.device; a GPU run was not measured).

    The predictor's device setup caps torch at cpu_count - 1 threads; an `on_predict_start`
    callback puts back `threads` (by default what the process had when this was built, which
    Snakemake sets from the job's `threads:`).
    """

    def __init__(self, model: Any, imgsz: int, conf: float, threads: int | None = None,
                 device: str = "cpu") -> None:
        import torch

        self.model, self.imgsz, self.conf, self.device = model, imgsz, conf, device
        model.add_callback("on_predict_start", set_threads(threads or torch.get_num_threads()))

    def __call__(self, frame: Frame) -> Any:
        bgr = np.ascontiguousarray(frame.rgb[..., ::-1])  # ultralytics takes OpenCV's BGR
        result = self.model.predict(bgr, imgsz=self.imgsz, conf=self.conf, device=self.device,
                                    verbose=False)[0]
        return result.boxes.cpu().numpy()


class YoloPerception:
    """Detector + BoT-SORT + target lock, behind the `Perception` protocol."""

    renders = True
    reads_segmentation = False  # YOLOv8 and GMC look at the RGB image only

    def __init__(self, detector: Detector, params: TrackerParams) -> None:
        import_ultralytics()
        from ultralytics.trackers.bot_sort import BOTSORT
        from ultralytics.trackers.utils.gmc import GMC

        self.detector = detector
        self.tracker = BOTSORT(args=tracker_args(params))
        # BOTSORT builds its GMC at downscale 2 whatever its yaml says; global motion is
        # estimated on the frame shrunk `gmc_downscale` times instead (tracker.gmc_downscale).
        self.tracker.gmc = GMC(method=params.gmc_method, downscale=params.gmc_downscale)
        self.reset()

    def reset(self) -> None:
        """A new episode: no tracks, no target, ids from 1 again."""
        self.tracker.reset()
        self.locked: int | None = None
        self.last_centre: tuple[float, float] | None = None
        self.id_changes = 0

    def observe(self, frame: Frame) -> Detection | None:
        bgr = cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR)  # GMC takes OpenCV's BGR
        tracks = self.tracker.update(self.detector(frame), bgr)
        row = self._target(tracks)
        if row is None:
            return None
        x1, y1, x2, y2, track_id, score = (float(v) for v in row[:6])
        self.last_centre = ((x1 + x2) / 2, (y1 + y2) / 2)
        return Detection(box=Box(x1, y1, x2, y2), confidence=score, track_id=int(track_id))

    def _target(self, tracks: np.ndarray) -> np.ndarray | None:
        """The row of `tracks` (x1, y1, x2, y2, id, score, cls, idx) that is the target."""
        if len(tracks) == 0:
            return None
        ids = tracks[:, 4].astype(int)
        if self.locked is not None and self.locked in ids:
            return tracks[int(np.flatnonzero(ids == self.locked)[0])]
        if self.locked is None or self.last_centre is None:
            pick = int(np.argmax(tracks[:, 5]))
        else:  # re-lock after a loss
            cx, cy = self.last_centre
            dist = [math.hypot((t[0] + t[2]) / 2 - cx, (t[1] + t[3]) / 2 - cy) for t in tracks]
            pick = int(np.argmin(dist))
            self.id_changes += 1
        self.locked = int(ids[pick])
        return tracks[pick]
