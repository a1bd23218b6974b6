"""Perception: the target's box in each camera frame (the `Perception` protocol, base.py).

Only names live here, so that the Snakefile can plan jobs by perception without importing the
detector, the tracker or the renderer.
"""

# The perceptions that run the trained YOLOv8 in the loop, so a job flying one needs the
# detector's weights (or its export, detector.runtime): YOLOv8 + BoT-SORT (`yolo`, tracker.py)
# and its raw detections without the tracker (`yolo_raw`, raw.py).
DETECTOR_PERCEPTIONS = ("yolo", "yolo_raw")
