"""YOLOv8 trained on the rendered dataset (paper Section 4.1.2), offline by construction.

Ultralytics reads its environment once, when it is first imported, and by default it checks
the network, installs missing packages and downloads fonts and weights. `import_ultralytics`
is therefore the only way this package imports it: it sets YOLO_OFFLINE=true,
YOLO_AUTOINSTALL=false, OPENVINO_TELEMETRY_OPTOUT=1 (the export) and a config dir inside the
project's results *before* the import, puts a font where ultralytics looks for Arial.ttf (so
`check_font` never reaches for the network), and refuses to go on if ultralytics was imported
earlier with other settings.

The model is built from its yaml (``yolov8n.yaml``): no COCO weights are fetched. A user who owns
weights names them in ``detector.weights``; their matching layers initialise the model.

On a CPU ultralytics sets torch to cpu_count - 1 threads (one on a 2-core machine) when it picks
the device; callbacks on ``on_pretrain_routine_start`` and ``on_val_start``, which run right after
each device pick, set the job's number instead (see benchmarks/bench_detector_threads.py).

Training and validation run on the job's torch device (vtd3.device): "cpu" in fp32, or a CUDA GPU
with ultralytics' automatic mixed precision (amp), its default there. Ultralytics checks AMP by
comparing the predictions of a downloaded yolo26n.pt in fp32 and fp16; offline it would try the
download anyway (a network timeout on a compute node without one) and then go on with AMP on, so
the training skips that check (`_no_amp_download`) and goes straight to where ultralytics' offline
path ends (its list of GPUs known to fail AMP, GTX 16xx and a few others, is skipped with it). A
GPU run was not measured: no GPU was available to this project.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from types import ModuleType
from typing import Any

import pandas as pd
import torch
import yaml

from vtd3.config import DetectorParams
from vtd3.jobs import atomic_path
from vtd3.perception.dataset import CLASS_NAMES

# Relative to the working directory: Snakemake runs every job from the project root.
ULTRALYTICS_CONFIG_DIR = Path("results") / "ultralytics"
# Ultralytics' results.csv columns of Fig. 8.
LOSSES = ("train/box_loss", "train/cls_loss", "train/dfl_loss",
          "val/box_loss", "val/cls_loss", "val/dfl_loss")
METRICS = ("metrics/precision(B)", "metrics/recall(B)", "metrics/mAP50(B)", "metrics/mAP50-95(B)")


class WeightsError(RuntimeError):
    """A detector weights file is missing or cannot be loaded; the message names the file."""


def import_ultralytics(config_dir: str | os.PathLike[str] | None = None) -> ModuleType:
    """Import ultralytics offline, with its settings and fonts under `config_dir`."""
    os.environ["YOLO_OFFLINE"] = "true"
    os.environ["YOLO_AUTOINSTALL"] = "false"
    # OpenVINO's model conversion (the detector export) otherwise sends usage telemetry to
    # google-analytics (tests/test_export.py caught it trying).
    os.environ["OPENVINO_TELEMETRY_OPTOUT"] = "1"
    first = "ultralytics" not in sys.modules
    if first:
        os.environ["YOLO_CONFIG_DIR"] = str(Path(config_dir or ULTRALYTICS_CONFIG_DIR).resolve())
    import ultralytics
    from ultralytics import utils

    if utils.ONLINE or utils.AUTOINSTALL:
        raise RuntimeError(
            "ultralytics was imported before vtd3 switched it offline (ONLINE="
            f"{utils.ONLINE}, AUTOINSTALL={utils.AUTOINSTALL}); import vtd3.perception first or "
            "set YOLO_OFFLINE=true and YOLO_AUTOINSTALL=false in the environment"
        )
    # No telemetry and no experiment-tracking integrations, in this project's own settings file.
    quiet = {key: False for key in ("sync", "clearml", "comet", "dvc", "mlflow", "raytune",
                                    "tensorboard", "wandb")}
    if first and any(utils.SETTINGS.get(key) for key in quiet):
        utils.SETTINGS.update(quiet)
    _provide_font(utils.USER_CONFIG_DIR)
    return ultralytics


def _provide_font(config_dir: Path) -> None:
    """Ultralytics' `check_font("Arial.ttf")` (run by every dataset check and by PIL labels)
    downloads the font unless it finds it in its config dir; matplotlib's own DejaVu Sans is
    put there under that name instead."""
    from matplotlib import font_manager

    target = config_dir / "Arial.ttf"
    if not target.exists():
        config_dir.mkdir(parents=True, exist_ok=True)
        with atomic_path(target) as tmp:
            shutil.copyfile(font_manager.findfont("DejaVu Sans", fallback_to_default=True), tmp)


def load_detector(path: str | os.PathLike[str]) -> Any:
    """The trained YOLO model in `path` (best.pt, or an export ultralytics loads); WeightsError
    naming the file if it is missing or is not an ultralytics checkpoint (truncated, corrupt,
    another format)."""
    weights = Path(path)
    if not (weights.is_file() or weights.is_dir()):  # an OpenVINO export is a folder
        raise WeightsError(f"detector weights {weights} not found (build them with "
                           "`snakemake --cores 2 results/detector/weights/best.pt`)")
    import_ultralytics()
    from ultralytics import YOLO

    try:
        return YOLO(str(weights), task="detect")
    except Exception as err:
        raise WeightsError(f"detector weights {weights} cannot be loaded: "
                           f"{type(err).__name__}: {err}") from err


def set_threads(threads: int) -> Callable[[object], None]:
    """An ultralytics callback that sets torch's CPU threads after ultralytics capped them."""

    def callback(_: object) -> None:
        torch.set_num_threads(threads)

    return callback


def build_model(params: DetectorParams, threads: int | None = None) -> Any:
    """The YOLO model of `params.model`, built from its yaml, optionally initialised from
    `params.weights`, with the callbacks that keep torch on `threads` CPU threads (the job's
    cores; by default `params.threads`, the detector rule's ask)."""
    import_ultralytics()
    from ultralytics import YOLO

    model = YOLO(params.model, task="detect")
    if params.weights is not None:
        weights = Path(params.weights)
        if not weights.is_file():
            raise WeightsError(f"detector.weights {weights} not found")
        try:
            model.load(str(weights))
        except Exception as err:
            raise WeightsError(f"detector.weights {weights} cannot be loaded: "
                               f"{type(err).__name__}: {err}") from err
    for event in ("on_pretrain_routine_start", "on_val_start"):
        model.add_callback(event, set_threads(params.threads if threads is None else threads))
    return model


def train_args(params: DetectorParams, device: str = "cpu") -> dict[str, Any]:
    """Ultralytics train arguments: the paper's settings from the config, and the fixed choices
    that keep the run offline, on `device` (mixed precision on a GPU, fp32 on the CPU) and free
    of ultralytics' own plots (Figs. 8 and 9 are drawn by vtd3.analysis.figures.perception)."""
    return dict(
        epochs=params.epochs, batch=params.batch, nbs=params.nbs, imgsz=params.imgsz,
        optimizer=params.optimizer,
        lr0=params.lr0, lrf=params.lrf, cos_lr=params.cos_lr, momentum=params.momentum,
        weight_decay=params.weight_decay, warmup_epochs=params.warmup_epochs,
        fliplr=params.fliplr, scale=params.scale, mosaic=params.mosaic,
        close_mosaic=params.close_mosaic, seed=params.seed, workers=params.workers,
        cache="ram" if params.cache else False,
        device=device, amp=device != "cpu", plots=False, exist_ok=True,
    )


@contextlib.contextmanager
def _no_amp_download() -> Iterator[None]:
    """Ultralytics' trainer without its AMP check, which fetches yolo26n.pt: AMP stays as
    asked (see the module docstring). Only a GPU training calls the check."""
    from ultralytics.engine import trainer

    check = trainer.check_amp
    trainer.check_amp = lambda model: True
    try:
        yield
    finally:
        trainer.check_amp = check


def dataset_view(dataset_dir: str | os.PathLike[str], splits: Mapping[str, Iterable[str]],
                 dest: str | os.PathLike[str]) -> Path:
    """A YOLO dataset of symlinks in `dest` to the given images (paths relative to
    `dataset_dir`, by split) and their labels; returns its data.yaml.

    Ultralytics writes a label cache beside every labels folder it reads. Training and
    validating on a view keeps those caches out of the dataset, which is the output of another
    job, and lets the validation pick one scenario's images.
    """
    root, view = Path(dataset_dir).resolve(), Path(dest)
    for split, images in splits.items():
        for image in images:
            label = Path(image.replace("images/", "labels/", 1)).with_suffix(".txt")
            for src, kind in ((root / image, "images"), (root / label, "labels")):
                if not src.is_file():
                    raise FileNotFoundError(f"dataset file {src} is missing")
                link = view / kind / split / src.name
                link.parent.mkdir(parents=True, exist_ok=True)
                link.symlink_to(src)
    data = view / "data.yaml"
    data.write_text(yaml.safe_dump({"path": str(view.resolve()), "train": "images/train",
                                    "val": "images/val", "names": dict(CLASS_NAMES)}))
    return data


def _by_split(index: pd.DataFrame) -> dict[str, list[str]]:
    return {split: list(index.loc[index["split"] == split, "image"]) for split in ("train", "val")}


def train_detector(params: DetectorParams, dataset_dir: str | os.PathLike[str],
                   index: pd.DataFrame, out_dir: str | os.PathLike[str],
                   callbacks: Mapping[str, Callable[[object], None]] | None = None,
                   threads: int | None = None, device: str = "cpu") -> dict[str, Any]:
    """Train on the dataset's train split, validating on its val split every epoch; write
    `out_dir/weights/best.pt` and `out_dir/results.csv`.

    Ultralytics' own run folder is `out_dir/train` (args.yaml, last.pt); best.pt and
    results.csv are copied out of it only after the run and its final validation succeed.
    `callbacks` adds ultralytics callbacks by event (progress hooks, instrumentation). It trains
    on torch `device` with `threads` CPU threads (by default `params.threads`).
    Returns a summary: wall time, epochs, seconds per epoch, threads, device.

    On a CPU shared with other jobs, start the process with OMP_WAIT_POLICY=PASSIVE, as the
    train_detector job does (workflow/scripts/train_detector.py says why).
    """
    out = Path(out_dir).resolve()
    threads = params.threads if threads is None else threads
    model = build_model(params, threads)
    for event, callback in (callbacks or {}).items():
        model.add_callback(event, callback)
    with tempfile.TemporaryDirectory(prefix="vtd3_train_") as tmp:
        data = dataset_view(dataset_dir, _by_split(index), tmp)
        start = time.perf_counter()
        with _no_amp_download():
            model.train(data=str(data), project=str(out), name="train",
                        **train_args(params, device))
        seconds = time.perf_counter() - start
    run = out / "train"
    (out / "weights").mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "weights" / "best.pt") as tmp:
        shutil.copyfile(run / "weights" / "best.pt", tmp)
    with atomic_path(out / "results.csv") as tmp:
        shutil.copyfile(run / "results.csv", tmp)
    return {"train_seconds": round(seconds, 1), "epochs": params.epochs,
            "seconds_per_epoch": round(seconds / params.epochs, 1), "threads": threads,
            "device": device}


def evaluate_detector(weights: str | os.PathLike[str], index: pd.DataFrame,
                      dataset_dir: str | os.PathLike[str], imgsz: int, batch: int,
                      threads: int, per_scenario: bool = True,
                      device: str = "cpu") -> dict[str, Any]:
    """Precision, recall, mAP50 and mAP50-95 on the validation split, overall (every val image,
    the car-free ones included) and per scenario (that scenario's val images only) unless
    `per_scenario` is False, computed in fp32 on torch `device`."""
    model = load_detector(weights)
    model.add_callback("on_val_start", set_threads(threads))
    val = index[index["split"] == "val"]
    groups = {"overall": val}
    if per_scenario:
        groups.update({str(s): g for s, g in val.groupby("scenario") if s != "empty"})
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory(prefix="vtd3_val_") as tmp:
        for name, rows in groups.items():
            images = list(rows["image"])
            data = dataset_view(dataset_dir, {"train": images, "val": images},
                                Path(tmp) / name)
            m = model.val(data=str(data), split="val", imgsz=imgsz, batch=batch, device=device,
                          workers=0, plots=False, verbose=False, project=tmp, name=f"{name}_run")
            out[name] = {"precision": float(m.box.mp), "recall": float(m.box.mr),
                         "mAP50": float(m.box.map50), "mAP50-95": float(m.box.map),
                         "images": len(rows), "instances": int(rows["bbox_x1"].notna().sum())}
    return out


def read_results(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Ultralytics' results.csv with the column names stripped of padding."""
    table = pd.read_csv(path)
    table.columns = [c.strip() for c in table.columns]
    return table
