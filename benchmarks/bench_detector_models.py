"""What a training batch and a detection cost for each detector model, measured interleaved.

    nice python benchmarks/bench_detector_models.py [--models yolov8n.yaml yolo11n.yaml
        yolo26n.yaml] [--channels-last] [--batch 16] [--rounds 5] [--threads 2]

A detector epoch is almost all forward, loss and backward (benchmarks/bench_detector_epoch.py
splits it), so the models' training costs compare as the cost of one batch: each model, built
from its yaml as the study builds it, takes a batch of `--batch` random 416 px images with
random car boxes through the forward pass, ultralytics' own loss (its target assignment
included) and the backward pass, each timed apart, and then one image through the
forward pass in eval mode (fp32 torch: the network part of a detection). The models take turns
in each round, in reversed order every other round, so a host whose speed drifts (a shared
virtual machine) shifts them alike; the medians over the rounds and their ratio to the first
model are printed. `--channels-last` adds the first model with channels-last tensors.
"""

from __future__ import annotations

import os

# As the train_detector job (workflow/scripts/train_detector.py): before torch loads.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import torch  # noqa: E402

from vtd3.perception.detector import import_ultralytics  # noqa: E402

IMGSZ = 416


def build(yaml: str, channels_last: bool):
    """The model of `yaml` in training mode with ultralytics' default hyperparameters (what its
    loss reads), as its trainer sets it up."""
    import_ultralytics()
    from ultralytics import YOLO
    from ultralytics.cfg import get_cfg

    model = YOLO(yaml, task="detect").model
    model.args = get_cfg()
    model.nc = 1
    for p in model.parameters():
        p.requires_grad_(True)
    if channels_last:
        model = model.to(memory_format=torch.channels_last)
    return model


def batch(n: int, channels_last: bool, generator: torch.Generator) -> dict:
    """`n` random images, each with one random car box (normalised xywh), as ultralytics'
    collate makes a batch."""
    img = torch.rand(n, 3, IMGSZ, IMGSZ, generator=generator)
    if channels_last:
        img = img.contiguous(memory_format=torch.channels_last)
    wh = 0.05 + 0.2 * torch.rand(n, 2, generator=generator)
    xy = 0.2 + 0.6 * torch.rand(n, 2, generator=generator)
    return {"img": img, "cls": torch.zeros(n, 1), "bboxes": torch.cat([xy, wh], 1),
            "batch_idx": torch.arange(n, dtype=torch.float32)}


def train_step(model, data: dict) -> dict[str, float]:
    """One batch's forward, loss (the target assignment included) and backward, timed apart."""
    model.train()
    t0 = time.perf_counter()
    preds = model(data["img"])
    t1 = time.perf_counter()
    loss, _ = model.loss(data, preds)
    t2 = time.perf_counter()
    loss.sum().backward()
    t3 = time.perf_counter()
    model.zero_grad(set_to_none=True)
    return {"forward": t1 - t0, "loss": t2 - t1, "backward": t3 - t2, "train": t3 - t0}


def detect_step(model, image: torch.Tensor) -> float:
    start = time.perf_counter()
    model.eval()
    with torch.inference_mode():
        model(image)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+",
                        default=["yolov8n.yaml", "yolo11n.yaml", "yolo26n.yaml"])
    parser.add_argument("--channels-last", action="store_true")
    parser.add_argument("--batch", type=int, default=16)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    variants = [(name, name, False) for name in args.models]
    if args.channels_last:
        variants.append((f"{args.models[0]} channels-last", args.models[0], True))
    models = {label: (build(yaml, cl), cl) for label, yaml, cl in variants}
    generator = torch.Generator().manual_seed(0)
    data = {cl: batch(args.batch, cl, generator) for cl in (False, True)}
    image = {cl: data[cl]["img"][:1] for cl in (False, True)}
    parts = ("forward", "loss", "backward", "train", "detect")
    times = {label: {part: [] for part in parts} for label in models}
    for model, cl in models.values():  # warm-up: allocations, oneDNN primitives
        train_step(model, data[cl])
        detect_step(model, image[cl])
    for r in range(args.rounds):
        order = list(models.items()) if r % 2 == 0 else list(reversed(models.items()))
        for label, (model, cl) in order:
            for part, seconds in train_step(model, data[cl]).items():
                times[label][part].append(seconds)
            times[label]["detect"].append(detect_step(model, image[cl]))
    med = {label: {k: statistics.median(v) for k, v in t.items()} for label, t in times.items()}
    first = med[variants[0][0]]
    print(f"\n{args.rounds} interleaved rounds, {args.threads} thread(s), batch {args.batch} at "
          f"{IMGSZ} px, load average {os.getloadavg()[0]:.1f}; medians")
    print(f"  {'model':34s} {'forward':>8s} {'loss':>6s} {'backward':>8s} {'batch (s)':>9s} "
          f"{'ratio':>6s} {'detect (ms)':>11s} {'ratio':>6s}")
    for label, m in med.items():
        print(f"  {label:34s} {m['forward']:8.3f} {m['loss']:6.3f} {m['backward']:8.3f} "
              f"{m['train']:9.3f} {m['train'] / first['train']:6.3f} "
              f"{1e3 * m['detect']:11.1f} {m['detect'] / first['detect']:6.3f}")


if __name__ == "__main__":
    main()
