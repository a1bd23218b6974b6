"""OpenVINO int8 variants of one trained detector: val mAP beside best.pt's and the network's time.

    python benchmarks/bench_int8.py [--weights results/detector/weights/best.pt]
        [--dataset results/dataset] [--imgsz 416] [--variants ours head ...] [--threads 2]

Each variant is `quantize_openvino` (the export job's int8: nncf, calibrated on every train image
at the loop's letterbox, full bias correction, the head's box decoding and sigmoids in fp32) with
one thing changed; every one starts from the same fp32 export of --weights and is validated as the
export job validates (`evaluate_detector` on the val split of --dataset beside best.pt, the job's
0.01 bar on the mAP difference), then the bare network is timed on one thread at the letterbox of a
16:9 frame at --imgsz (median of 100 inferences, process CPU time):

    ours          the export job's int8 (nncf's overflow fix where the CPU lacks VNNI, else off)
    box_1x1       + the box branch's last 1x1 convolutions in fp32
    box_branch    + the whole box branch (cv2) in fp32
    head          + the whole detection head (model.22) in fp32
    first_conv    + the first convolution in fp32
    overflow_fix  nncf's overflow fix on the first convolution (its weights on 7 bits)
    overflow_off  nncf's overflow fix off (full 8-bit weights)
    performance   nncf's PERFORMANCE preset (symmetric activations)
    fast_bias     nncf's fast bias correction (ultralytics' choice)
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from vtd3.perception import export
from vtd3.perception.detector import dataset_view, evaluate_detector

ROOT = Path(__file__).resolve().parents[1]


def variants() -> dict[str, dict]:
    """Name -> (keep_fp32, nncf options) of `quantize_openvino`."""
    import nncf
    from nncf.quantization.advanced_parameters import (
        AdvancedQuantizationParameters,
        OverflowFix,
    )

    def box_1x1(name: str) -> bool:
        return ".22.cv2." in name and name.split(".22.cv2.", 1)[1][2:3] == "2"

    return {
        "ours": {},
        "box_1x1": {"keep_fp32": box_1x1},
        "box_branch": {"keep_fp32": lambda name: ".22.cv2." in name},
        "head": {"keep_fp32": lambda name: ".22." in name},
        "first_conv": {"keep_fp32": lambda name: name.startswith("__module.model.0.")},
        "overflow_fix": {"advanced_parameters": AdvancedQuantizationParameters(
            overflow_fix=OverflowFix.FIRST_LAYER)},
        "overflow_off": {"advanced_parameters": AdvancedQuantizationParameters(
            overflow_fix=OverflowFix.DISABLE)},
        "performance": {"preset": nncf.QuantizationPreset.PERFORMANCE},
        "fast_bias": {"fast_bias_correction": True},
    }


def network_ms(xml: Path, imgsz: int) -> float:
    """Median time of one inference of the bare network on one thread, 16:9 letterbox."""
    import openvino as ov

    frame = np.zeros((round(imgsz * 9 / 16), imgsz, 3), np.uint8)
    height = export.letterbox(imgsz)(image=frame).shape[0]  # as the loop letterboxes it
    core = ov.Core()
    model = core.read_model(str(xml))
    model.reshape([1, 3, height, imgsz])
    compiled = core.compile_model(model, "CPU", {"PERFORMANCE_HINT": "LATENCY",
                                                 "INFERENCE_NUM_THREADS": 1})
    request = compiled.create_infer_request()
    x = np.random.default_rng(0).random((1, 3, height, imgsz), dtype=np.float32)
    for _ in range(10):
        request.infer({0: x})
    times = []
    for _ in range(100):
        start = time.process_time()
        request.infer({0: x})
        times.append(time.process_time() - start)
    return 1e3 * float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", type=Path, default=ROOT / "results/detector/weights/best.pt")
    parser.add_argument("--dataset", type=Path, default=ROOT / "results/dataset")
    parser.add_argument("--imgsz", type=int, default=416, help="the detector's (the study's: 416)")
    parser.add_argument("--variants", nargs="+", default=list(variants()))
    parser.add_argument("--threads", type=int, default=2, help="of the export and validation")
    args = parser.parse_args()
    table = variants()
    unknown = sorted(set(args.variants) - set(table))
    if unknown:
        raise SystemExit(f"unknown variants {unknown}; expected some of {list(table)}")
    index = pd.read_csv(args.dataset / "index.csv")
    base = evaluate_detector(args.weights, index, args.dataset, args.imgsz, 1, args.threads,
                             False)["overall"]
    print(f"best.pt at {args.imgsz} px: val mAP50 {base['mAP50']:.4f}, mAP50-95 "
          f"{base['mAP50-95']:.4f} ({base['images']} images)")
    with tempfile.TemporaryDirectory(prefix="vtd3_int8_bench_") as tmp:
        tmp = Path(tmp)
        fp32 = export.model_path(tmp / "fp32", "openvino", "fp32")
        export.export_detector(args.weights, fp32, "openvino", "fp32", args.imgsz)
        print(f"{'fp32':13s} network {network_ms(fp32, args.imgsz):6.2f} ms")
        # The export job's calibration set: the train split, as a view (no label caches).
        calibration = dataset_view(args.dataset, {"train": list(
            index.loc[index["split"] == "train", "image"])}, tmp / "calibration")
        for name in args.variants:
            folder = export.ultralytics_path(export.model_path(tmp / name, "openvino", "int8"))
            shutil.copytree(export.ultralytics_path(fp32), folder)
            xml = folder / fp32.name
            export.quantize_openvino(xml, calibration, args.imgsz, **table[name])
            got = evaluate_detector(folder, index, args.dataset, args.imgsz, 1, args.threads,
                                    False)["overall"]
            diff = {key: got[key] - base[key] for key in ("mAP50", "mAP50-95")}
            verdict = "within" if max(map(abs, diff.values())) <= 0.01 else "over"
            print(f"{name:13s} network {network_ms(xml, args.imgsz):6.2f} ms, val mAP50 "
                  f"{got['mAP50']:.4f} ({diff['mAP50']:+.4f}), mAP50-95 {got['mAP50-95']:.4f} "
                  f"({diff['mAP50-95']:+.4f}): {verdict} the export job's 0.01", flush=True)


if __name__ == "__main__":
    main()
