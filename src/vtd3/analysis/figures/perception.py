"""Figures 7-9 of the paper for the perception stage, drawn with matplotlib alone (ultralytics'
own plots are off: they would want a downloaded font and cost training time).

- Fig. 7 `fig07_dataset`: validation examples of the three scenarios, near to far, each frame
  with its label box and a zoom on the car.
- Fig. 8 `fig08_detector_training`: losses and metrics per epoch from ultralytics' results.csv,
  raw and smoothed, as in the paper.
- Fig. 9 `fig09_detections`: the trained detector on validation images of each scenario, its
  boxes and confidences over the label box.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import cv2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from vtd3.analysis.figures.common import save  # noqa: E402
from vtd3.perception.dataset import SCENARIOS  # noqa: E402
from vtd3.perception.detector import LOSSES, METRICS, read_results  # noqa: E402

TITLES = {"unoccluded": "Unoccluded", "front_occluded": "Front occluded",
          "rear_occluded": "Rear occluded"}
DISTANCE_QUANTILES = (0.05, 0.35, 0.65, 0.95)


def examples(index: pd.DataFrame, scenario: str, quantiles: Sequence[float]) -> pd.DataFrame:
    """Validation images of `scenario` at the given quantiles of distance (near to far); the
    training split fills in when the validation split is too small (smoke configs)."""
    rows = index[(index["scenario"] == scenario) & (index["split"] == "val")]
    if len(rows) < len(quantiles):
        rows = index[index["scenario"] == scenario]
    rows = rows.sort_values("distance_m").reset_index(drop=True)
    if rows.empty:
        raise ValueError(f"the dataset index has no {scenario} image")
    picks = sorted({min(len(rows) - 1, round(q * (len(rows) - 1))) for q in quantiles})
    return rows.iloc[picks]


def _image(dataset_dir: Path, image: str) -> np.ndarray:
    bgr = cv2.imread(str(dataset_dir / image))
    if bgr is None:
        raise FileNotFoundError(f"dataset image {dataset_dir / image} is missing or unreadable")
    return bgr[..., ::-1]


def _zoom_window(box: tuple[float, float, float, float], shape: tuple[int, ...]
                 ) -> tuple[float, float, float, float]:
    """A 16:9 window around the box, 3 times its size and at least 64 px wide."""
    x1, y1, x2, y2 = box
    w = max(64.0, 3.0 * max(x2 - x1, (y2 - y1) * 16 / 9))
    h = w * 9 / 16
    cx, cy = (x1 + x2) / 2, (y1 + y2) / 2
    cx = float(np.clip(cx, w / 2, shape[1] - w / 2))
    cy = float(np.clip(cy, h / 2, shape[0] - h / 2))
    return cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2


def _panel(ax: plt.Axes, rgb: np.ndarray, boxes: list[tuple[tuple[float, ...], str, str]],
           focus: tuple[float, float, float, float] | None, caption: str) -> None:
    """The frame with its boxes, and a zoom on `focus` in an inset at the top."""
    ax.imshow(rgb)
    ax.set_axis_off()
    ax.set_title(caption, fontsize=7)
    for (x1, y1, x2, y2), color, _ in boxes:
        ax.add_patch(Rectangle((x1, y1), x2 - x1, y2 - y1, fill=False, color=color, lw=0.8))
    if focus is None:
        return
    zx1, zy1, zx2, zy2 = _zoom_window(focus, rgb.shape)
    ax.add_patch(Rectangle((zx1, zy1), zx2 - zx1, zy2 - zy1, fill=False, color="white",
                           lw=0.6, ls=":"))
    left = (zx1 + zx2) / 2 > rgb.shape[1] / 2  # the inset goes on the side away from the car
    inset = ax.inset_axes((0.01 if left else 0.6, 0.6, 0.39, 0.39))
    inset.imshow(rgb)
    inset.set_xlim(zx1, zx2)
    inset.set_ylim(zy2, zy1)
    inset.set_xticks([])
    inset.set_yticks([])
    for side in inset.spines.values():
        side.set_color("white")
    for (x1, y1, x2, y2), color, text in boxes:
        inset.add_patch(Rectangle((x1, y1), x2 - x1, y2 - y1, fill=False, color=color, lw=1.2))
        if text:
            inset.text(x1, y1 - 1, text, color="white", fontsize=6, va="bottom",
                       bbox=dict(facecolor=color, alpha=0.8, pad=0.5, lw=0))


def _label_box(row: pd.Series) -> tuple[float, float, float, float]:
    return row["bbox_x1"], row["bbox_y1"], row["bbox_x2"], row["bbox_y2"]


def fig07_dataset(index: pd.DataFrame, dataset_dir: str | os.PathLike[str],
                  png: str | os.PathLike[str], pdf: str | os.PathLike[str]) -> None:
    """Paper Fig. 7: one row per scenario, validation examples from near to far."""
    root = Path(dataset_dir)
    cols = len(DISTANCE_QUANTILES)
    fig, axes = plt.subplots(len(SCENARIOS), cols, figsize=(3.2 * cols, 2.1 * len(SCENARIOS)),
                             squeeze=False)
    for r, scenario in enumerate(SCENARIOS):
        picks = examples(index, scenario, DISTANCE_QUANTILES)
        for c in range(cols):
            ax = axes[r, c]
            if c >= len(picks):
                ax.set_axis_off()
                continue
            row = picks.iloc[c]
            box = _label_box(row)
            caption = (f"{TITLES[scenario]}: {row['distance_m']:.0f} m, alt {row['altitude_m']:.1f}"
                       f" m, {100 * row['visible_fraction']:.0f} % visible")
            _panel(ax, _image(root, row["image"]), [(box, "yellow", "")], box, caption)
    fig.suptitle("Rendered vehicle dataset (validation examples; yellow: label from the "
                 "segmentation mask)", fontsize=9)
    fig.tight_layout()
    save(fig, png, pdf)


def _smooth(values: np.ndarray, window: int = 5) -> np.ndarray:
    """Centred moving median (shorter windows at the ends): one spiking epoch does not bend
    its neighbours' curve, as a mean would."""
    series = pd.Series(values)
    return series.rolling(window, center=True, min_periods=1).median().to_numpy()


def fig08_detector_training(results_csv: str | os.PathLike[str], png: str | os.PathLike[str],
                            pdf: str | os.PathLike[str]) -> None:
    """Paper Fig. 8: the three losses (train and val) and the four metrics per epoch."""
    table = read_results(results_csv)
    missing = [c for c in (*LOSSES, *METRICS) if c not in table.columns]
    if missing:
        raise ValueError(f"{results_csv} lacks the columns {missing}")
    panels = [*LOSSES[:3], *METRICS[:2], *LOSSES[3:], *METRICS[2:]]
    fig, axes = plt.subplots(2, 5, figsize=(15, 5.5))
    epochs = table["epoch"].to_numpy()
    for ax, column in zip(axes.flat, panels, strict=True):
        values = table[column].to_numpy(float)
        ax.plot(epochs, values, ".-", color="tab:blue", lw=1, ms=3, label="per epoch")
        if len(values) >= 3:
            ax.plot(epochs, _smooth(values), ":", color="tab:orange", lw=1.5, label="smoothed")
        ax.set_title(column.replace("(B)", ""), fontsize=9)
        if column in LOSSES:  # log scale: an early spike must not flatten the rest
            ax.set_yscale("log")
        ax.set_xlabel("epoch", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("YOLOv8 training on the rendered dataset", fontsize=10)
    fig.tight_layout()
    save(fig, png, pdf)


def fig09_detections(model: object, index: pd.DataFrame, dataset_dir: str | os.PathLike[str],
                     imgsz: int, png: str | os.PathLike[str], pdf: str | os.PathLike[str],
                     conf: float = 0.25, device: str = "cpu") -> None:
    """Paper Fig. 9: detections (red, with confidence) and labels (yellow) on validation images
    of each scenario; `model` is an ultralytics YOLO (vtd3.perception.detector.load_detector),
    run on torch `device`."""
    root = Path(dataset_dir)
    quantiles = DISTANCE_QUANTILES[:3]
    fig, axes = plt.subplots(len(SCENARIOS), len(quantiles),
                             figsize=(3.4 * len(quantiles), 2.2 * len(SCENARIOS)), squeeze=False)
    for r, scenario in enumerate(SCENARIOS):
        picks = examples(index, scenario, quantiles)
        for c in range(len(quantiles)):
            ax = axes[r, c]
            if c >= len(picks):
                ax.set_axis_off()
                continue
            row = picks.iloc[c]
            rgb = _image(root, row["image"])
            result = model.predict(np.ascontiguousarray(rgb[..., ::-1]), imgsz=imgsz, conf=conf,
                                   device=device, verbose=False)[0]
            label = _label_box(row)
            boxes = [(label, "yellow", "")]
            found = result.boxes.cpu().numpy()
            scores, xyxys = found.conf, found.xyxy
            for k in np.argsort(scores):  # the best last, so that its label is drawn on top
                boxes.append((tuple(float(v) for v in xyxys[k]), "red", f"car {scores[k]:.2f}"))
            best = f"best conf {scores.max():.2f}" if len(scores) else "no detection"
            caption = f"{TITLES[scenario]}, {row['distance_m']:.0f} m: {best}"
            _panel(ax, rgb, boxes, label, caption)
    fig.suptitle(f"Detections on validation images (red: YOLOv8 at conf >= {conf}; "
                 "yellow: label)", fontsize=9)
    fig.tight_layout()
    save(fig, png, pdf)
