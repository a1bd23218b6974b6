"""How far the trained detector's box is from the true box: the noise of the training fast path.

The fast path (`perception/projected.py`) projects the car's shape into the camera instead of
rendering and detecting it, so its boxes are exact. To train on boxes like YOLO's, it perturbs
each one with the detector's own error, measured on the rendered dataset's validation images
where the whole car is visible (the training env has no walls):

    e_q = q_YOLO - q_true          q in (cx, cy, w, h), pixels
    e_q ~ N(bias_q * size, (alpha_q + beta_q * size)^2)

with size the true box width for cx and w, its height for cy and h. A car's box shrinks as
1/distance, so a std linear in its size is a std that falls with distance (alpha, in pixels,
the floor that quantisation and the detector's stride leave); the bias is a fraction of the
size. Fitted by least squares of sqrt(pi/2) |e_q - bias_q size| on size (for a normal
residual, its expected magnitude times sqrt(pi/2) is its std), with alpha, beta >= 0.

The draws are independent per frame: BoT-SORT's Kalman filter makes the error of successive
rollout boxes correlated, which this model leaves out (stated in the report).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vtd3.jobs import write_json
from vtd3.sim.camera import Box

QUANTITIES = ("cx", "cy", "w", "h")
SIZE_OF = {"cx": "w", "cy": "h", "w": "w", "h": "h"}  # which true size scales each error
MATCH_IOU = 0.3  # a detection this close to the true box is the car; below it, a miss
FULL_VIEW = 0.99  # visible fraction of a validation car counted as unoccluded


class BoxNoiseError(ValueError):
    """A box-noise model cannot be fitted or read; the message says which file or why."""


@dataclass(frozen=True)
class ErrorModel:
    """One quantity's error: mean bias * size, std alpha + beta * size (pixels)."""

    bias: float
    alpha: float
    beta: float

    def std(self, size: float) -> float:
        return self.alpha + self.beta * size


@dataclass(frozen=True)
class BoxNoise:
    """The detector's box error per quantity, and the share of full-view cars it missed."""

    errors: Mapping[str, ErrorModel]
    miss_rate: float
    samples: int

    def perturb(self, box: Box, rng: np.random.Generator) -> Box:
        """`box` with one draw of the detector's error on its centre and size."""
        w, h = box.x2 - box.x1, box.y2 - box.y1
        true = {"cx": box.center_x, "cy": 0.5 * (box.y1 + box.y2), "w": w, "h": h}
        size = {"w": w, "h": h}
        noisy = {}
        for q in QUANTITIES:
            s, model = size[SIZE_OF[q]], self.errors[q]
            noisy[q] = true[q] + model.bias * s + rng.normal(0.0, model.std(s))
        half_w, half_h = max(noisy["w"], 1.0) / 2, max(noisy["h"], 1.0) / 2
        return Box(noisy["cx"] - half_w, noisy["cy"] - half_h,
                   noisy["cx"] + half_w, noisy["cy"] + half_h)

    def state_std(self, box: Box, x_des: float) -> tuple[float, float]:
        """The std of (s1, s2) of Eqs. (7)-(8) that this noise gives a box like `box`:
        s1 moves with the centre (sigma_cx / x_des), s2 with the relative area, whose std is
        about that of w and h relative to their size added in quadrature."""
        w, h = box.x2 - box.x1, box.y2 - box.y1
        s1 = self.errors["cx"].std(w) / x_des
        s2 = math.hypot(self.errors["w"].std(w) / w, self.errors["h"].std(h) / h)
        return s1, s2

    def save(self, path: str | os.PathLike[str]) -> None:
        write_json(path, {"errors": {q: asdict(m) for q, m in self.errors.items()},
                          "miss_rate": self.miss_rate, "samples": self.samples})


def load_box_noise(path: str | os.PathLike[str]) -> BoxNoise:
    """Read a fitted model; a missing or malformed file raises BoxNoiseError naming it."""
    path = Path(path)
    try:
        raw = json.loads(path.read_text())
        errors = {q: ErrorModel(**{k: float(raw["errors"][q][k]) for k in ("bias", "alpha",
                                                                            "beta")})
                  for q in QUANTITIES}
        noise = BoxNoise(errors, float(raw["miss_rate"]), int(raw["samples"]))
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise BoxNoiseError(f"box-noise model {path} cannot be read: {err!r}") from err
    for q, model in noise.errors.items():
        values = (model.bias, model.alpha, model.beta)
        if not all(map(math.isfinite, values)) or model.alpha < 0 or model.beta < 0:
            raise BoxNoiseError(f"box-noise model {path}: {q} has bias, alpha, beta {values}; "
                                "each must be finite and alpha, beta >= 0")
    if not 0.0 <= noise.miss_rate <= 1.0:
        raise BoxNoiseError(f"box-noise model {path}: miss_rate {noise.miss_rate} is no share")
    return noise


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def box_errors(truths: Sequence[np.ndarray], detections: Sequence[np.ndarray]) -> pd.DataFrame:
    """Per image: the true box (x1, y1, x2, y2), the best-matching detection's error on each
    quantity, or NaN where no detection reaches MATCH_IOU (a miss)."""
    rows = []
    for truth, found in zip(truths, detections, strict=True):
        best = max(found, key=lambda d: _iou(truth, d), default=None)
        row = {"w": truth[2] - truth[0], "h": truth[3] - truth[1], "matched": False}
        row.update({f"e_{q}": math.nan for q in QUANTITIES})
        if best is not None and _iou(truth, best) >= MATCH_IOU:
            t = _centre_size(truth)
            d = _centre_size(best)
            row.update({f"e_{q}": d[q] - t[q] for q in QUANTITIES}, matched=True)
        rows.append({"size_w": row.pop("w"), "size_h": row.pop("h"), **row})
    return pd.DataFrame(rows)


def _centre_size(b: np.ndarray) -> dict[str, float]:
    return {"cx": 0.5 * (b[0] + b[2]), "cy": 0.5 * (b[1] + b[3]), "w": b[2] - b[0],
            "h": b[3] - b[1]}


def _nonnegative_line(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Least-squares (alpha, beta) of y = alpha + beta x with both >= 0: the unconstrained
    line if it is, else the better of the two one-parameter fits on a bound."""
    beta, alpha = np.polyfit(x, y, 1)
    if alpha >= 0 and beta >= 0:
        return float(alpha), float(beta)
    through_origin = max(float(x @ y / (x @ x)), 0.0)
    flat = max(float(y.mean()), 0.0)
    if np.sum((y - through_origin * x) ** 2) <= np.sum((y - flat) ** 2):
        return 0.0, through_origin
    return flat, 0.0


def fit_box_noise(errors: pd.DataFrame) -> BoxNoise:
    """Fit the bias and the linear std of every quantity on `box_errors`' table."""
    matched = errors[errors["matched"]]
    if len(matched) < 3:
        raise BoxNoiseError(
            f"the detector matched {len(matched)} of {len(errors)} full-view validation cars "
            f"(IoU >= {MATCH_IOU}); at least 3 are needed to fit its box noise"
        )
    models = {}
    for q in QUANTITIES:
        size = matched[f"size_{SIZE_OF[q]}"].to_numpy(float)
        e = matched[f"e_{q}"].to_numpy(float)
        bias = float(np.mean(e / size))
        spread = math.sqrt(math.pi / 2) * np.abs(e - bias * size)
        alpha, beta = _nonnegative_line(size, spread)
        models[q] = ErrorModel(bias, alpha, beta)
    return BoxNoise(models, miss_rate=float(1.0 - errors["matched"].mean()),
                    samples=len(matched))


def full_view_validation(index: pd.DataFrame) -> pd.DataFrame:
    """The validation images whose car is wholly visible: the training env's kind of view."""
    rows = index[(index["split"] == "val") & (index["visible_fraction"] >= FULL_VIEW)]
    return rows[rows["bbox_x1"].notna()]


def detect_validation(weights: str | os.PathLike[str], index: pd.DataFrame,
                      dataset_dir: str | os.PathLike[str], imgsz: int,
                      conf: float, device: str = "cpu",
                      threads: int | None = None) -> pd.DataFrame:
    """Run the detector on every full-view validation image, on torch `device` with `threads`
    CPU threads (by default ultralytics' own choice), and tabulate its box errors, beside each
    image's distance."""
    import cv2

    from vtd3.perception.detector import load_detector, set_threads

    model = load_detector(weights)
    if threads is not None:
        model.add_callback("on_predict_start", set_threads(threads))
    rows = full_view_validation(index)
    truths, found = [], []
    for _, row in rows.iterrows():
        image = cv2.imread(str(Path(dataset_dir) / row["image"]))
        if image is None:
            raise BoxNoiseError(f"validation image {row['image']} cannot be read")
        result = model.predict(image, imgsz=imgsz, conf=conf, device=device, verbose=False)[0]
        truths.append(row[["bbox_x1", "bbox_y1", "bbox_x2", "bbox_y2"]].to_numpy(float))
        found.append(list(result.boxes.xyxy.cpu().numpy()))
    table = box_errors(truths, found)
    table.insert(0, "distance_m", rows["distance_m"].to_numpy())
    table.insert(0, "image", rows["image"].to_numpy())
    return table


def noise_summary(model: BoxNoise, errors: pd.DataFrame) -> dict[str, Any]:
    """The model's std of each quantity at the nearest, the median and the farthest matched
    distance, beside the measured spread: what the report states."""
    matched = errors[errors["matched"]]
    out: dict[str, Any] = {"samples": model.samples, "miss_rate": model.miss_rate, "at": []}
    for label, pick in (("near", matched["distance_m"].idxmin()),
                        ("median", (matched["distance_m"] - matched["distance_m"].median())
                         .abs().idxmin()),
                        ("far", matched["distance_m"].idxmax())):
        row = matched.loc[pick]
        sizes = {"w": row["size_w"], "h": row["size_h"]}
        out["at"].append({
            "label": label, "distance_m": float(row["distance_m"]),
            **{f"std_{q}": model.errors[q].std(sizes[SIZE_OF[q]]) for q in QUANTITIES},
        })
    return out
