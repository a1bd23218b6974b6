"""Gain of lifting ultralytics' CPU thread cap: training epochs with 1 thread (what ultralytics
would use on a 2-core machine, cpu_count - 1) and with more, timed from the start to the end of
each training epoch (validation excluded).

    nice -n 10 python benchmarks/bench_detector_threads.py [--epochs 1] [--threads 1 2]

Needs the rendered dataset (results/dataset/index.csv). Prints seconds per epoch and the
threads torch actually used during the training batches. OMP_WAIT_POLICY=ACTIVE in the
environment (default here: PASSIVE, as the training job) shows what OpenMP's default spinning
costs on a shared machine.
"""

from __future__ import annotations

import os

# As the train_detector job (workflow/scripts/train_detector.py): before torch loads.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import pandas as pd  # noqa: E402

from vtd3.config import load_config  # noqa: E402
from vtd3.perception.detector import train_detector  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def one_run(cfg, threads: int, epochs: int, dataset: Path) -> tuple[float, int]:
    import torch

    params = dataclasses.replace(cfg.detector, threads=threads, epochs=epochs, close_mosaic=0)
    starts, seconds, used = [], [], []
    callbacks = {
        "on_train_epoch_start": lambda _: starts.append(time.perf_counter()),
        "on_train_epoch_end": lambda _: seconds.append(time.perf_counter() - starts[-1]),
        "on_train_batch_end": lambda _: used.append(torch.get_num_threads()),
    }
    with tempfile.TemporaryDirectory() as tmp:
        train_detector(params, dataset, pd.read_csv(dataset / "index.csv"), tmp, callbacks)
    return sum(seconds) / len(seconds), max(used)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=1)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--dataset", type=Path, default=ROOT / "results/dataset")
    args = parser.parse_args()
    cfg = load_config(ROOT / "config/config.yaml")
    results = {n: one_run(cfg, n, args.epochs, args.dataset) for n in args.threads}
    base = results[args.threads[0]][0]
    print(f"\nimgsz {cfg.detector.imgsz}, batch {cfg.detector.batch}, {cfg.detector.model}, "
          f"OMP_WAIT_POLICY={os.environ['OMP_WAIT_POLICY']}, load average "
          f"{os.getloadavg()[0]:.1f}")
    for n, (seconds, used) in results.items():
        print(f"threads {n} (torch used {used}): {seconds:6.1f} s/epoch  x{base / seconds:.2f}")


if __name__ == "__main__":
    main()
