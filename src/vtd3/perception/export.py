"""The trained YOLOv8 as a CPU inference model: export (ultralytics) and inference (the runtime).

`export_detector` turns `best.pt` into the configured runtime's model through ultralytics' own
export, offline: the runtime is a pinned dependency (pyproject.toml), ultralytics is imported
with auto-install off (vtd3.perception.detector.import_ultralytics), and int8 calibration reads
the project's own rendered train split, never coco8. OpenVINO's int8 is quantised here, with
nncf, from ultralytics' fp32 model (`quantize_openvino`): ultralytics calibrates on square
416 x 416 letterboxes with nncf's fast bias correction, where the loop feeds 416 x 256 ones, and
that cost 0.013 val mAP50-95, over the export job's 0.01 (docs/performance.md). Files, by
`detector.runtime` and `detector.precision`:

    openvino  results/detector/export/openvino_{precision}/best_openvino_model/best.xml (+ .bin,
              metadata.yaml); fp16 stores the weights in half precision
    onnx      results/detector/export/onnx_{precision}/best.onnx

`ExportedDetector` runs that file on the rendered frames of the loop. It does what ultralytics'
predictor does for a dynamic-shape export (letterbox to the smallest multiple of the stride,
RGB in [0, 1], non-maximum suppression at IoU 0.7, boxes scaled back) but owns the runtime's
session, so that it runs on the job's threads (ultralytics' OpenVINO backend takes every core)
and compiles the model once for the camera's fixed letterboxed shape (a static shape runs faster
than the dynamic one). The steps around the network are kept cheap, since they spend issue 13's
15 ms budget too: OpenVINO reads the uint8 letterbox itself (its preprocessing converts and
scales inside the compiled model), and the non-maximum suppression is `suppress`, in numpy: the
same boxes as ultralytics' torch `non_max_suppression`, which cost 1.2 ms a frame. The compute
precision is the runtime's default for the file, exactly what ultralytics' validator measured
for `metrics.json`: OpenVINO computes an fp32 or fp16 file in bf16 on a CPU with bf16 units
(AVX-512 BF16 or AMX) and in fp32 on one without.

Both runtimes run on the CPU, whatever the config's `device` (vtd3.device): the export is made
and validated on the CPU, and `ExportedDetector` runs OpenVINO's CPU plugin or ONNX Runtime's CPU
provider. On a GPU the detector runs best.pt in torch instead: the config check refuses device
cuda with runtime openvino or onnx (vtd3.config.checks.check_device), and device auto on a host
with a GPU trains there but still runs the exported detector on the CPU, as configured. A GPU
export (TensorRT, ONNX Runtime's CUDA provider) was not measured: no GPU was available.

Only `model_path` is needed to plan the workflow, so this module imports nothing heavy at the top
(the Snakefile imports it).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from vtd3.sim.camera import Frame

RUNTIMES = ("openvino", "onnx", "torch")
PRECISIONS = ("fp32", "fp16", "int8")
# Ultralytics' export precision argument (`quantize=`) by precision.
_QUANTIZE = {"fp32": None, "fp16": 16, "int8": 8}
# Ultralytics' predictor and validator defaults that the exported path must repeat.
NMS_IOU = 0.7
MAX_DET = 300
_CLASS_OFFSET = 7680  # ultralytics' max_wh: the shift that keeps each class's boxes apart


def model_path(root: str | os.PathLike[str], runtime: str, precision: str) -> Path:
    """The file a runtime loads, under `root` (results/detector/export)."""
    folder = Path(root) / f"{runtime}_{precision}"
    if runtime == "openvino":
        return folder / "best_openvino_model" / "best.xml"
    if runtime == "onnx":
        return folder / "best.onnx"
    raise ValueError(f"runtime {runtime!r} has no exported model; expected openvino or onnx")


def ultralytics_path(path: str | os.PathLike[str]) -> Path:
    """The path ultralytics' YOLO() loads for `path`: an OpenVINO model is known by its folder."""
    path = Path(path)
    return path.parent if path.suffix == ".xml" else path


def export_detector(weights: str | os.PathLike[str], out: str | os.PathLike[str], runtime: str,
                    precision: str, imgsz: int, calibration: str | os.PathLike[str] | None = None,
                    ) -> Path:
    """Export `weights` to `out` (a `model_path`) with a dynamic input shape; int8 calibrates
    on the train split of the dataset yaml `calibration`. Returns `out`.

    Ultralytics writes beside the .pt it exports, so the export runs on a copy in a temporary
    folder and only its finished result is moved to `out`.
    """
    if precision not in PRECISIONS:
        raise ValueError(f"precision {precision!r}; expected one of {', '.join(PRECISIONS)}")
    if precision == "int8" and calibration is None:
        raise ValueError("an int8 export needs the calibration dataset yaml")
    out = Path(out)
    from vtd3.perception.detector import import_ultralytics

    import_ultralytics()
    from ultralytics import YOLO

    # OpenVINO int8 starts from the fp32 model, quantised below.
    ours = runtime == "openvino" and precision == "int8"
    with tempfile.TemporaryDirectory(prefix="vtd3_export_") as tmp:
        source = Path(tmp) / "best.pt"
        shutil.copyfile(weights, source)
        extra: dict[str, Any] = {"simplify": False} if runtime == "onnx" else {}
        if precision == "int8" and not ours:
            extra.update(data=str(calibration), split="train")
        made = Path(YOLO(str(source), task="detect").export(
            format=runtime, imgsz=imgsz, dynamic=True,
            quantize=None if ours else _QUANTIZE[precision], device="cpu", **extra))
        if ours:
            quantize_openvino(made / source.with_suffix(".xml").name, calibration, imgsz)
        target = ultralytics_path(out)
        if target.exists():
            shutil.rmtree(target) if target.is_dir() else target.unlink()
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(made), str(target))
    if not out.is_file():
        raise RuntimeError(f"the {runtime} export of {weights} wrote no {out}")
    return out


def letterbox(imgsz: int) -> Any:
    """Ultralytics' letterbox to the smallest multiple of the stride that holds a frame scaled to
    `imgsz` on its longest side: what its predictor feeds a dynamic-shape model (416 x 256 for
    the 16:9 frames here)."""
    from ultralytics.data.augment import LetterBox

    return LetterBox((imgsz, imgsz), auto=True, stride=32)


def model_input(letterboxed: np.ndarray) -> np.ndarray:
    """An RGB uint8 image (H, W, 3) as the network's input: (1, 3, H, W) float32 in [0, 1]."""
    return np.ascontiguousarray(letterboxed.transpose(2, 0, 1)[None], dtype=np.float32) / 255.0


def suppress(raw: np.ndarray, conf: float, iou: float = NMS_IOU,
             max_det: int = MAX_DET) -> np.ndarray:
    """Ultralytics' `non_max_suppression` for one image of a YOLOv8 head's raw output (1, 4 +
    classes, anchors), in numpy: rows (x1, y1, x2, y2, score, class) of the best class per
    anchor scoring above `conf`, greedy class-aware suppression of boxes overlapping a better
    one by IoU above `iou` (torchvision's rule), best first, at most `max_det`."""
    pred = np.asarray(raw, dtype=np.float32)[0]
    scores = pred[4:]
    cls = scores.argmax(0)
    score = scores[cls, np.arange(pred.shape[1])]
    keep = score > conf
    xy, wh, score, cls = pred[:2, keep].T, pred[2:4, keep].T, score[keep], cls[keep]
    rows = np.concatenate([xy - wh / 2, xy + wh / 2, score[:, None],
                           cls[:, None].astype(np.float32)], axis=1)
    # Classes apart, as ultralytics does it: boxes of different classes never overlap.
    x1, y1, x2, y2 = (rows[:, :4] + rows[:, 5:6] * _CLASS_OFFSET).T
    area = (x2 - x1) * (y2 - y1)
    order, kept = np.argsort(-score, kind="stable"), []
    while order.size and len(kept) < max_det:
        best, order = order[0], order[1:]
        kept.append(best)
        w = (np.minimum(x2[best], x2[order]) - np.maximum(x1[best], x1[order])).clip(0)
        h = (np.minimum(y2[best], y2[order]) - np.maximum(y1[best], y1[order])).clip(0)
        inter = w * h
        order = order[inter / (area[best] + area[order] - inter) <= iou]
    return rows[kept]


def head_scope(model: Any) -> list[str]:
    """The operations of an OpenVINO YOLOv8 model that int8 would harm most: the detection head's
    box decoding (its distribution focal loss, the anchor arithmetic) and every sigmoid. They
    stay in fp32, as ultralytics' own int8 export keeps them; the head is the module of the
    model's last sigmoid (the class scores)."""
    ops = model.get_ordered_ops()
    sigmoids = [op.get_friendly_name() for op in ops if op.get_type_name() == "Sigmoid"]
    if not sigmoids:
        raise ValueError("no Sigmoid in the model: not a YOLOv8 detection model")
    head = sigmoids[-1].split("/", 1)[0]
    return [op.get_friendly_name() for op in ops if op.get_type_name() == "Sigmoid"
            or op.get_friendly_name().startswith((f"{head}/", f"{head}.dfl"))]


def has_vnni(cpuinfo: str | os.PathLike[str] = "/proc/cpuinfo") -> bool:
    """Whether this CPU's int8 multiply-add accumulates without saturating (AVX-512 VNNI,
    AVX-VNNI or AMX), from the flags of `cpuinfo`; False where there is no such file."""
    try:
        lines = Path(cpuinfo).read_text().splitlines()
    except OSError:
        return False
    flags = next((ln.split(":", 1)[1].split() for ln in lines if ln.startswith("flags")), [])
    return not {"avx512_vnni", "avx_vnni", "amx_int8"}.isdisjoint(flags)


def quantize_openvino(xml: str | os.PathLike[str], calibration: str | os.PathLike[str],
                      imgsz: int, keep_fp32: Callable[[str], bool] | None = None,
                      **options: Any) -> None:
    """Quantise the fp32 OpenVINO model `xml` to int8 in place (nncf post-training
    quantisation), calibrated on every train image of the dataset yaml `calibration`.
    `keep_fp32` (an operation's name -> bool) leaves more operations than `head_scope` in fp32
    and `options` override the nncf.quantize arguments below: benchmarks/bench_int8.py measures
    such variants; the export job uses neither.

    The calibration images are letterboxed exactly as `ExportedDetector` letterboxes a frame,
    so the activation ranges are those of the loop's inputs. nncf's full bias correction
    (`fast_bias_correction=False`) re-fits every quantised layer's bias on them; on the study's
    detector it kept val mAP50-95 within 0.003 of best.pt's, against 0.0074 with the fast
    correction and 0.013 for ultralytics' export (docs/performance.md). The MIXED preset
    quantises weights symmetrically and activations asymmetrically (YOLO's SiLU outputs are not
    centred on zero). nncf's overflow fix (the first convolution's weights on half the 8-bit
    range) is for CPUs whose int8 multiply-add saturates, those without VNNI; on a CPU with
    VNNI the weights keep the full range: there, on a detector whose int8 the fix put at
    -0.0149 val mAP50-95 (refused), the full range gave -0.0060 (docs/performance.md). The
    model is quantised for the CPU that exports it, which is the CPU that runs it, except on a
    cluster whose nodes differ.
    """
    import cv2
    import nncf
    import openvino as ov
    import yaml
    from nncf.quantization.advanced_parameters import AdvancedQuantizationParameters

    data = yaml.safe_load(Path(calibration).read_text())
    folder = Path(data.get("path", Path(calibration).parent)) / data["train"]
    images = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".png", ".jpg", ".jpeg"))
    if not images:
        raise ValueError(f"no calibration images in {folder} (the train split of {calibration})")
    box = letterbox(imgsz)
    samples = [model_input(box(image=cv2.cvtColor(cv2.imread(str(p)), cv2.COLOR_BGR2RGB)))
               for p in images]
    model = ov.Core().read_model(str(xml))
    fp32 = head_scope(model)
    if keep_fp32 is not None:
        fp32 += [op.get_friendly_name() for op in model.get_ordered_ops()
                 if op.get_friendly_name() not in fp32 and keep_fp32(op.get_friendly_name())]
    # The full 8-bit weight range where the CPU has VNNI; else nncf's default overflow fix.
    overflow = nncf.OverflowFix.DISABLE if has_vnni() else nncf.OverflowFix.FIRST_LAYER
    settings: dict[str, Any] = {
        "preset": nncf.QuantizationPreset.MIXED, "subset_size": len(samples),
        "fast_bias_correction": False, "ignored_scope": nncf.IgnoredScope(names=fp32),
        "advanced_parameters": AdvancedQuantizationParameters(overflow_fix=overflow)}
    quantized = nncf.quantize(model, nncf.Dataset(samples), **{**settings, **options})
    xml = Path(xml)
    with tempfile.TemporaryDirectory(prefix="vtd3_int8_", dir=xml.parent) as tmp:
        made = Path(tmp) / xml.name
        # Uncompressed: the layers left out of int8 keep their fp32 weights.
        ov.save_model(quantized, str(made), compress_to_fp16=False)
        for suffix in (".xml", ".bin"):
            shutil.move(str(made.with_suffix(suffix)), str(xml.with_suffix(suffix)))


class ExportedDetector:
    """An exported YOLOv8 as a `Detector` (vtd3.perception.tracker): a frame in, ultralytics
    `Boxes` (numpy) out, on `threads` CPU threads. `inference_precision` (OpenVINO only, e.g.
    "bf16") overrides the runtime's default compute precision: benchmarks/bench_perception.py
    measures it; the study keeps the default, which is what the export job validated."""

    def __init__(self, path: str | os.PathLike[str], imgsz: int, conf: float,
                 threads: int | None = None, inference_precision: str | None = None) -> None:
        from vtd3.perception.detector import WeightsError, import_ultralytics

        import_ultralytics()
        self.path, self.conf = Path(path), conf
        if not self.path.is_file():
            raise WeightsError(f"exported detector {self.path} not found (build it with "
                               f"`snakemake --cores 2 {self.path}`)")
        if threads is None:
            import torch

            threads = torch.get_num_threads()
        self.threads, self.inference_precision = threads, inference_precision
        self.letterbox = letterbox(imgsz)
        self._shape: tuple[int, ...] | None = None
        self._run: Any = None

    def _compile(self, shape: tuple[int, ...]) -> Any:
        """The runtime's session for uint8 letterboxes of `shape` (1, H, W, 3), returning the
        raw (1, 5, N) output."""
        if self.path.suffix == ".xml":
            import openvino as ov
            from openvino.preprocess import PrePostProcessor

            core = ov.Core()
            model = core.read_model(str(self.path))
            model.reshape([shape[0], shape[3], shape[1], shape[2]])
            ppp = PrePostProcessor(model)  # the uint8 letterbox in, `model_input` inside
            ppp.input().tensor().set_element_type(ov.Type.u8).set_layout(ov.Layout("NHWC"))
            ppp.input().model().set_layout(ov.Layout("NCHW"))
            ppp.input().preprocess().convert_element_type(ov.Type.f32).scale(255.0)
            model = ppp.build()
            settings: dict[str, Any] = {"PERFORMANCE_HINT": "LATENCY",
                                        "INFERENCE_NUM_THREADS": self.threads}
            if self.inference_precision is not None:
                settings["INFERENCE_PRECISION_HINT"] = self.inference_precision
            compiled = core.compile_model(model, "CPU", settings)
            request = compiled.create_infer_request()
            return lambda x: request.infer({0: x})[compiled.output(0)]
        import onnxruntime as ort

        options = ort.SessionOptions()
        options.intra_op_num_threads, options.inter_op_num_threads = self.threads, 1
        session = ort.InferenceSession(str(self.path), options,
                                       providers=["CPUExecutionProvider"])
        name = session.get_inputs()[0].name
        return lambda x: session.run(None, {name: model_input(x[0])})[0]

    def __call__(self, frame: Frame) -> Any:
        from ultralytics.engine.results import Boxes
        from ultralytics.utils.ops import scale_boxes

        x = self.letterbox(image=frame.rgb)[None]  # (1, H, W, 3) uint8
        if x.shape != self._shape:
            self._run, self._shape = self._compile(x.shape), x.shape
        det = suppress(self._run(x), self.conf)
        det[:, :4] = scale_boxes(x.shape[1:3], det[:, :4], frame.rgb.shape[:2])
        return Boxes(det, orig_shape=frame.rgb.shape[:2])


class ExportAccuracyError(RuntimeError):
    """The exported model's validation metrics moved more than allowed from the torch model's."""


def export_and_validate(weights: str | os.PathLike[str], out: str | os.PathLike[str],
                        runtime: str, precision: str, imgsz: int, threads: int,
                        torch_metrics: dict[str, Any], index: Any,
                        dataset_dir: str | os.PathLike[str], tolerance: float = 0.01,
                        per_scenario: bool = True) -> dict[str, Any]:
    """Export `weights`, validate the export on the dataset's val split exactly as
    `evaluate_detector` validated best.pt (`torch_metrics`, metrics.json), and return both side
    by side with their differences. ExportAccuracyError where val mAP50 or mAP50-95 (overall)
    moved by more than `tolerance`: a faster model that sees differently is not the same study.
    """
    import time

    from vtd3.perception.detector import _by_split, dataset_view, evaluate_detector

    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="vtd3_calib_") as tmp:
        # A view of symlinks: ultralytics' label caches stay out of the dataset job's output.
        calibration = dataset_view(dataset_dir, _by_split(index), tmp)
        path = export_detector(weights, out, runtime, precision, imgsz, calibration)
    seconds = time.perf_counter() - start
    exported = evaluate_detector(ultralytics_path(path), index, dataset_dir, imgsz, 1, threads,
                                 per_scenario)
    difference = {key: exported["overall"][key] - torch_metrics["overall"][key]
                  for key in ("mAP50", "mAP50-95")}
    result = {"runtime": runtime, "precision": precision, "cpu_vnni": has_vnni(),
              "tolerance": tolerance,
              "export_seconds": round(seconds, 1), "difference": difference,
              "torch": {k: v for k, v in torch_metrics.items() if k != "training"},
              "exported": exported}
    worst = max(difference, key=lambda k: abs(difference[k]))
    if abs(difference[worst]) > tolerance:
        raise ExportAccuracyError(
            f"the {runtime} {precision} export {path} moved val {worst} by "
            f"{difference[worst]:+.4f} (torch {torch_metrics['overall'][worst]:.4f}, exported "
            f"{exported['overall'][worst]:.4f}), more than {tolerance}; choose another "
            "detector.precision")
    return result
