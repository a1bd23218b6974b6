"""Where a detector training epoch goes: waiting for the data loader (decode, mosaic and the
other augmentations, collation) against the batches' forward, backward and optimiser step, and
the epoch's validation; per variant of the study's detector settings.

    nice python benchmarks/bench_detector_epoch.py [--epochs 2] [--dataset results/dataset] \
        [--variant LABEL KEY=VALUE ...] [--baseline-src /path/to/other/checkout/src]

Each `--variant` is a label and `detector` keys that override config/config.yaml's (validated as
the config is), e.g. `--variant w1 workers=1 --variant y11 model=yolo11n.yaml`; the study's own
settings are the first variant, `study`. `--baseline-src` runs the study's settings once more
with another checkout's code (its config/config.yaml), in a child process, and prints it first:
the same numbers of that code from the same run. Each variant trains `--epochs` epochs, the last
without mosaic (as the study's last `close_mosaic` epochs), and reports each epoch apart. Needs
the rendered dataset.

A shared virtual machine's speed drifts by 10-30 % within minutes, which a list of variants run
one after the other reads as differences between them: `--rounds 2` or more runs the whole list
again in reversed order every other round, so that each variant's rounds bracket the others'.
"""

from __future__ import annotations

import os

# As the train_detector job (workflow/scripts/train_detector.py): before torch loads.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from vtd3.config import load_config, merge  # noqa: E402
from vtd3.perception.detector import read_results, train_detector  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


class EpochClock:
    """Ultralytics callbacks that split each epoch's time: the loader's (from the epoch's start
    or the last batch's end to the next batch's start), the batches' and the validation's."""

    def __init__(self) -> None:
        self.epochs: list[dict[str, float]] = []
        self._mark = 0.0

    def _lap(self) -> float:
        now = time.perf_counter()
        lap, self._mark = now - self._mark, now
        return lap

    def callbacks(self) -> dict:
        def epoch_start(_):
            self.epochs.append({"loader": 0.0, "batches": 0.0, "val": 0.0, "epoch": 0.0})
            self._start = self._mark = time.perf_counter()

        def batch_start(_):
            self.epochs[-1]["loader"] += self._lap()

        def batch_end(_):
            self.epochs[-1]["batches"] += self._lap()

        def epoch_end(_):
            self.epochs[-1]["loader"] += self._lap()  # the loader's teardown or reset
            self._val = time.perf_counter()

        def fit_epoch_end(_):
            self.epochs[-1]["val"] = time.perf_counter() - self._val
            self.epochs[-1]["epoch"] = time.perf_counter() - self._start

        return {"on_train_epoch_start": epoch_start, "on_train_batch_start": batch_start,
                "on_train_batch_end": batch_end, "on_train_epoch_end": epoch_end,
                "on_fit_epoch_end": fit_epoch_end}


def value(text: str):
    """A KEY=VALUE's value as YAML reads it (1 -> int, ram -> str, true -> bool)."""
    return yaml.safe_load(text)


def run_variant(config: Path, overrides: dict, epochs: int, dataset: Path) -> dict:
    raw = load_config(config).raw
    detector = {**overrides, "epochs": epochs, "close_mosaic": 1,
                "warmup_epochs": min(raw["detector"].get("warmup_epochs", 3.0), epochs - 1)}
    cfg = load_config(merge(raw, {"detector": detector}))
    clock = EpochClock()
    with tempfile.TemporaryDirectory(prefix="vtd3_bench_") as tmp:
        train_detector(cfg.detector, dataset, pd.read_csv(dataset / "index.csv"), tmp,
                       clock.callbacks())
        last = read_results(Path(tmp) / "results.csv").iloc[-1]
    return {"epochs": clock.epochs, "mAP50": float(last["metrics/mAP50(B)"]),
            "mAP50-95": float(last["metrics/mAP50-95(B)"]),
            "model": cfg.detector.model}


def baseline(src: Path, epochs: int, dataset: Path) -> dict:
    """The study's settings under the code of checkout `src`, in a child process."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "result.json"
        subprocess.run([sys.executable, __file__, "--epochs", str(epochs), "--dataset",
                        str(dataset), "--config", str(src.parent / "config" / "config.yaml"),
                        "--only-study", "--json", str(out)],
                       env={**os.environ, "PYTHONPATH": str(src)}, check=True)
        return json.loads(out.read_text())["study"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=2)
    parser.add_argument("--dataset", type=Path, default=ROOT / "results/dataset")
    parser.add_argument("--config", type=Path, default=ROOT / "config/config.yaml")
    parser.add_argument("--variant", nargs="+", action="append", default=[],
                        metavar=("LABEL", "KEY=VALUE"))
    parser.add_argument("--baseline-src", type=Path)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--only-study", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--json", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.epochs < 2:
        parser.error("--epochs must be at least 2: one with mosaic, one without")
    variants = {"study": {}}
    for label, *pairs in [] if args.only_study else args.variant:
        bad = [p for p in pairs if "=" not in p]
        if bad:
            parser.error(f"--variant {label}: {bad[0]!r} is not KEY=VALUE")
        variants[label] = {k: value(v) for k, v in (p.split("=", 1) for p in pairs)}
    runs = [(label, overrides) for label, overrides in variants.items()]
    if args.baseline_src:
        runs.insert(0, (f"study at {args.baseline_src.parent.name}", None))
    results = {}
    for r in range(args.rounds):
        for label, overrides in runs if r % 2 == 0 else runs[::-1]:
            key = label if args.rounds == 1 else f"{label} (round {r + 1})"
            results[key] = (baseline(args.baseline_src.resolve(), args.epochs,
                                     args.dataset.resolve())
                            if overrides is None else
                            run_variant(args.config, overrides, args.epochs, args.dataset))
    if args.json:
        args.json.write_text(json.dumps(results))
        return
    print(f"\nseconds per epoch (mosaic epochs, then the last without), load average "
          f"{os.getloadavg()[0]:.1f}")
    print(f"  {'variant':32s} {'epoch':>4s} {'loader':>8s} {'batches':>8s} {'val':>6s} "
          f"{'epoch':>7s} {'mAP50':>6s} {'mAP50-95':>8s}")
    for label, result in results.items():
        for n, e in enumerate(result["epochs"], 1):
            maps = (f" {result['mAP50']:6.3f} {result['mAP50-95']:8.3f}"
                    if n == len(result["epochs"]) else "")
            print(f"  {label:32s} {n:4d} {e['loader']:8.1f} {e['batches']:8.1f} {e['val']:6.1f} "
                  f"{e['epoch']:7.1f}{maps}")


if __name__ == "__main__":
    main()
