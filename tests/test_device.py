"""The config's `device`: resolved in the job (auto and cpu to "cpu" on this host, which has no
GPU; cuda without CUDA stops with the key named), refused with a CPU-only detector runtime, and
handed to every call that takes a device: ultralytics' train, val and predict, SB3's TD3 and its
load. The calls are spied on (a GPU is never touched: none is available here); where a test
pretends that CUDA is there, the spy records the device and runs on the CPU.
"""

from __future__ import annotations

import types
from pathlib import Path

import cv2
import gymnasium as gym
import numpy as np
import pytest
import torch
from conftest import EXACT_BOXES_CAPS_SIGMA, config_with

from vtd3.config import ConfigError
from vtd3.device import asks_for_gpu, torch_device, use_cores
from vtd3.perception import box_noise, detector, tracker

TORCH_DETECTOR = {"runtime": "torch", "precision": "fp32"}


@pytest.fixture()
def cuda(monkeypatch):
    """torch as it would be on a host with two GPUs."""
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "device_count", lambda: 2)


@pytest.fixture()
def no_cuda(monkeypatch):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)


# ----------------------------------------------------------------------------- resolving


def test_cpu_and_auto_resolve_to_the_cpu_on_this_host():
    assert not torch.cuda.is_available()  # the premise of these tests: no GPU here
    assert torch_device("cpu") == "cpu"
    assert torch_device("auto") == "cpu"


def test_auto_and_cuda_resolve_to_a_gpu_where_torch_sees_one(cuda):
    assert torch_device("auto") == "cuda:0"
    assert torch_device("cuda") == "cuda:0"
    assert torch_device("cuda:1") == "cuda:1"
    assert torch_device(torch_device("cuda:1")) == "cuda:1"  # a resolved name resolves to itself
    with pytest.raises(ConfigError, match=r"invalid config at 'device': 'cuda:2' names GPU 2, "
                                          r"and torch sees 2 on this host"):
        torch_device("cuda:2")


@pytest.mark.parametrize("name", ["cuda", "cuda:0", "cuda:3"])
def test_cuda_without_cuda_stops_with_the_key_named(no_cuda, name):
    with pytest.raises(ConfigError, match=rf"invalid config at 'device': '{name}' needs a CUDA "
                                          r"GPU, and torch .* sees none on this host"):
        torch_device(name)


def test_the_planner_asks_for_a_gpu_from_the_name_alone(no_cuda):
    assert asks_for_gpu("cuda") and asks_for_gpu("cuda:1")
    assert not asks_for_gpu("cpu") and not asks_for_gpu("auto")


def test_a_jobs_pools_follow_its_cores():
    before = (cv2.getNumThreads(), torch.get_num_threads())
    try:
        use_cores(1)
        assert (cv2.getNumThreads(), torch.get_num_threads()) == (1, 1)
    finally:
        cv2.setNumThreads(before[0])
        torch.set_num_threads(before[1])


# ----------------------------------------------------------------------------- the config check


@pytest.mark.parametrize("runtime", ["openvino", "onnx"])
def test_an_explicit_gpu_with_a_cpu_runtime_is_refused_naming_both_keys(runtime):
    with pytest.raises(ConfigError, match=rf"invalid config at 'detector/runtime': '{runtime}' "
                                          r"is a CPU runtime, and device is 'cuda:1'"):
        config_with(device="cuda:1", detector={"runtime": runtime, "precision": "fp32"})


def test_the_gpu_with_torch_and_auto_with_any_runtime_pass():
    assert config_with(device="cuda", detector=TORCH_DETECTOR).device == "cuda"
    assert config_with(device="auto").detector.runtime == "openvino"  # the study's


# ----------------------------------------------------------------------------- ultralytics


class FakeYolo:
    """An ultralytics YOLO that records what it is asked and finds one box per image."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, dict]] = []
        self.callbacks: dict[str, list] = {}

    def add_callback(self, event, callback):
        self.callbacks.setdefault(event, []).append(callback)

    def predict(self, image, **kwargs):
        detector.import_ultralytics()
        from ultralytics.engine.results import Boxes

        self.calls.append(("predict", kwargs))
        box = torch.tensor([[10.0, 10.0, 40.0, 30.0, 0.9, 0.0]])  # as on a device: torch
        return [types.SimpleNamespace(boxes=Boxes(box, orig_shape=image.shape[:2]))]

    def val(self, **kwargs):
        self.calls.append(("val", kwargs))
        return types.SimpleNamespace(box=types.SimpleNamespace(mp=1.0, mr=1.0, map50=1.0, map=1.0))

    def train(self, **kwargs):
        from ultralytics.engine import trainer

        self.calls.append(("train", kwargs))
        self.amp_check = trainer.check_amp(None)  # what ultralytics' trainer would call
        run = Path(kwargs["project"]) / kwargs["name"]
        (run / "weights").mkdir(parents=True)
        (run / "weights" / "best.pt").write_bytes(b"weights")
        (run / "results.csv").write_text("epoch\n1\n")


@pytest.fixture()
def fake_yolo(monkeypatch):
    model = FakeYolo()
    monkeypatch.setattr(detector, "load_detector", lambda weights: model)
    monkeypatch.setattr(detector, "build_model", lambda params, threads=None: model)
    return model


@pytest.fixture(scope="module")
def dataset(tiny_cfg, tmp_path_factory):
    from vtd3.perception.dataset import render_dataset

    out = tmp_path_factory.mktemp("dataset")
    return out, render_dataset(tiny_cfg, out, progress=False)


def test_train_args_run_fp32_on_the_cpu_and_mixed_precision_on_a_gpu(cfg):
    assert detector.train_args(cfg.detector)["device"] == "cpu"
    assert detector.train_args(cfg.detector)["amp"] is False
    on_gpu = detector.train_args(cfg.detector, "cuda:1")
    assert on_gpu["device"] == "cuda:1" and on_gpu["amp"] is True


def test_the_detectors_training_and_validation_get_the_device(tiny_cfg, dataset, fake_yolo,
                                                             tmp_path):
    detector.import_ultralytics()
    from ultralytics.engine import trainer

    check = trainer.check_amp
    root, index = dataset
    summary = detector.train_detector(tiny_cfg.detector, root, index, tmp_path, threads=1,
                                      device="cuda:1")
    (_, args), = fake_yolo.calls
    assert args["device"] == "cuda:1" and args["amp"] is True
    # AMP stays on without ultralytics' check, which would fetch yolo26n.pt; restored after.
    assert fake_yolo.amp_check is True and trainer.check_amp is check
    assert summary["device"] == "cuda:1" and summary["threads"] == 1
    metrics = detector.evaluate_detector(tmp_path / "weights" / "best.pt", index, root, 160, 8, 1,
                                         device="cuda:1")
    vals = [kwargs for call, kwargs in fake_yolo.calls if call == "val"]
    assert len(vals) == len(metrics) > 1  # overall and per scenario
    assert {kwargs["device"] for kwargs in vals} == {"cuda:1"}


def test_the_box_noise_and_fig9_predict_on_the_device(tiny_cfg, dataset, fake_yolo, tmp_path):
    from vtd3.analysis.figures.perception import fig09_detections

    root, index = dataset
    errors = box_noise.detect_validation("best.pt", index, root, 160, 0.1, "cuda:1", threads=1)
    assert len(errors) == len(box_noise.full_view_validation(index)) > 0
    assert fake_yolo.callbacks["on_predict_start"]  # the job's threads, after ultralytics' cap
    fig09_detections(fake_yolo, index, root, 160, tmp_path / "f.png", tmp_path / "f.pdf",
                     device="cuda:1")
    devices = {kwargs["device"] for call, kwargs in fake_yolo.calls}
    assert devices == {"cuda:1"} and len(fake_yolo.calls) > len(errors)


def test_the_loops_detector_predicts_on_the_resolved_device(monkeypatch, tmp_path, cuda):
    from vtd3.loop.evaluation import make_perception

    built, real = [], tracker.YoloDetector
    monkeypatch.setattr(tracker, "YoloDetector",
                        lambda *args: built.append(args) or (lambda frame: None))
    monkeypatch.setattr(detector, "load_detector", lambda weights: "model")
    cfg = config_with(detector=TORCH_DETECTOR)
    make_perception(cfg, "yolo", {"weights": "best.pt"}, "auto", 3)
    make_perception(cfg, "yolo_raw", {"weights": "best.pt"}, "cuda:1", 3)
    assert [args[3:] for args in built] == [(3, "cuda:0"), (3, "cuda:1")]

    model = FakeYolo()
    detect = real(model, 160, 0.1, threads=1, device="cuda:1")
    frame = types.SimpleNamespace(rgb=np.zeros((90, 160, 3), np.uint8))
    assert len(detect(frame)) == 1
    assert model.calls == [("predict", {"imgsz": 160, "conf": 0.1, "device": "cuda:1",
                                        "verbose": False})]


# ----------------------------------------------------------------------------- stable-baselines3


def test_the_td3_policy_loads_on_the_resolved_device(monkeypatch, tmp_path):
    from vtd3.control import td3
    from vtd3.loop.evaluation import make_controller

    cfg = config_with()
    size = (4 if cfg.td3.observe_command else 2) * cfg.td3.frame_stack
    asked = []

    class FakeTD3:
        observation_space = gym.spaces.Box(-1.0, 1.0, (size,), np.float32)

        @classmethod
        def load(cls, path, device):
            asked.append(device)
            return cls()

    monkeypatch.setattr(td3, "TD3", FakeTD3)
    model = tmp_path / "model.zip"
    model.write_bytes(b"")
    make_controller(cfg, "td3", {"model": str(model)})
    make_controller(cfg, "td3", {"model": str(model)}, "auto")
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "device_count", lambda: 1)
    make_controller(cfg, "td3", {"model": str(model)}, "auto")
    assert asked == ["cpu", "cpu", "cuda:0"]


def test_td3_trains_on_the_device_it_is_given(monkeypatch):
    from vtd3.loop.evaluation import make_training_perception
    from vtd3.rl import training

    cfg = config_with(env={"box_noise": "none"},
                      td3={"random_steps": 20, "noise_steps": 10, "policy_steps": 10,
                           "train_freq": 10, "gradient_steps": 2, "batch_size": 8,
                           "caps_sigma": EXACT_BOXES_CAPS_SIGMA})
    asked = []
    build = training.build_model

    def spy(cfg, env, seed, caps_sigma=None, device="cpu"):
        asked.append(device)
        return build(cfg, env, seed, caps_sigma, "cpu")

    monkeypatch.setattr(training, "build_model", spy)
    result = training.train_td3(cfg, make_training_perception(cfg, {}, 0), 0, progress=False,
                                device="cuda:1")
    assert asked == ["cuda:1"] and len(result.log) == 40
