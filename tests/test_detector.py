"""YOLOv8 training: offline (every socket refused and none tried), on the configured threads,
weights that load and predict, and weights files that are missing or corrupt named in the error.

One epoch from scratch detects nothing yet, so these tests check loading and predicting, not
accuracy; the quality bar is measured by the train_detector job (docs/study.md)."""

from __future__ import annotations

import dataclasses
import socket

import numpy as np
import pytest
import torch
from conftest import config_with

from vtd3.perception.dataset import render_dataset
from vtd3.perception.detector import (
    LOSSES,
    METRICS,
    WeightsError,
    build_model,
    evaluate_detector,
    import_ultralytics,
    load_detector,
    read_results,
    train_args,
    train_detector,
)


def block_network(mp: pytest.MonkeyPatch) -> list[str]:
    """Refuse every connection and name lookup; return the list that records each attempt."""
    attempts: list[str] = []

    def refuse(*args, **kwargs):
        attempts.append(repr(args[:2]))
        raise OSError("network disabled by the test")

    for owner, name in ((socket.socket, "connect"), (socket.socket, "connect_ex"),
                        (socket, "create_connection"), (socket, "getaddrinfo")):
        mp.setattr(owner, name, refuse)
    return attempts


@pytest.fixture()
def no_network(monkeypatch):
    return block_network(monkeypatch)


@pytest.fixture(scope="module")
def tiny_set(tiny_cfg, tmp_path_factory):
    out = tmp_path_factory.mktemp("dataset")
    return out, render_dataset(tiny_cfg, out, progress=False)


@pytest.fixture(scope="module")
def trained(tiny_cfg, tiny_set, tmp_path_factory):
    """One epoch with every socket refused; records torch's threads during the batches."""
    out_dir = tmp_path_factory.mktemp("detector")
    seen: list[int] = []
    spy = {"on_train_batch_end": lambda _: seen.append(torch.get_num_threads())}
    with pytest.MonkeyPatch.context() as mp:
        attempts = block_network(mp)
        summary = train_detector(tiny_cfg.detector, *tiny_set, out_dir, spy)
    return out_dir, summary, attempts, seen


def test_one_epoch_offline_writes_weights_and_results(trained):
    out_dir, summary, attempts, _ = trained
    assert attempts == []  # not only refused: never tried
    assert (out_dir / "weights" / "best.pt").stat().st_size > 1_000_000
    table = read_results(out_dir / "results.csv")
    assert len(table) == 1
    assert set(LOSSES) | set(METRICS) <= set(table.columns)
    assert np.isfinite(table[list(LOSSES[:3])].to_numpy()).all()
    assert summary["epochs"] == 1 and summary["train_seconds"] > 0


def test_training_uses_the_configured_threads(trained):
    """Ultralytics alone would run at cpu_count - 1 threads; the callback sets the config's."""
    _, _, _, seen = trained
    assert seen and set(seen) == {2}


def test_trained_weights_load_and_predict(trained, tiny_set):
    out_dir, *_ = trained
    model = load_detector(out_dir / "weights" / "best.pt")
    assert model.names == {0: "car"}
    frame = np.zeros((180, 320, 3), np.uint8)
    result = model.predict(frame, imgsz=160, conf=0.001, device="cpu", verbose=False)[0]
    assert result.boxes.data.shape[1] == 6 and result.orig_shape == (180, 320)


def test_metrics_overall_and_per_scenario(trained, tiny_cfg, tiny_set):
    out_dir, *_ = trained
    root, index = tiny_set
    metrics = evaluate_detector(out_dir / "weights" / "best.pt", index, root, 160, 8, 2)
    assert set(metrics) == {"overall", "unoccluded", "front_occluded", "rear_occluded"}
    assert not list(root.rglob("*.cache"))  # ultralytics' label caches stayed out of the dataset
    val = index[index["split"] == "val"]
    assert metrics["overall"]["images"] == len(val)
    for values in metrics.values():
        for key in ("precision", "recall", "mAP50", "mAP50-95"):
            assert 0.0 <= values[key] <= 1.0
        assert values["mAP50-95"] <= values["mAP50"]


def test_paper_training_settings(cfg):
    args = train_args(cfg.detector)
    assert args["optimizer"] == "SGD" and args["momentum"] == 0.937
    assert args["weight_decay"] == 0.0005 and args["lr0"] == 0.01
    assert args["lr0"] * args["lrf"] == pytest.approx(0.0001) and args["cos_lr"] is True
    assert args["fliplr"] > 0 and args["scale"] > 0
    assert args["plots"] is False and args["device"] == "cpu"
    assert args["nbs"] == args["batch"]  # one optimizer step per batch, no accumulation
    # The study decodes and augments in the training thread, with no image cache.
    assert args["workers"] == 0 and args["cache"] is False


def test_loader_settings_reach_ultralytics():
    cfg = config_with(detector={"workers": 1, "cache": True})
    args = train_args(cfg.detector)
    assert args["workers"] == 1 and args["cache"] == "ram"


def test_built_from_yaml_offline(cfg, no_network):
    model = build_model(cfg.detector)
    assert no_network == []
    assert not model.ckpt  # nothing loaded: built from yolov8n.yaml
    import ultralytics.utils as utils

    assert utils.ONLINE is False and utils.AUTOINSTALL is False
    assert (utils.USER_CONFIG_DIR / "Arial.ttf").is_file()  # so check_font never downloads


def test_user_weights_initialise_the_model(cfg, trained):
    out_dir, *_ = trained
    params = dataclasses.replace(cfg.detector, weights=str(out_dir / "weights" / "best.pt"))
    model = build_model(params)
    source = load_detector(out_dir / "weights" / "best.pt").model.state_dict()
    loaded = model.model.state_dict()
    assert torch.equal(loaded["model.0.conv.weight"], source["model.0.conv.weight"])


def test_missing_weights_name_the_file(cfg, tmp_path):
    missing = tmp_path / "nowhere" / "best.pt"
    with pytest.raises(WeightsError, match=str(missing)):
        load_detector(missing)
    with pytest.raises(WeightsError, match=str(missing)):
        build_model(dataclasses.replace(cfg.detector, weights=str(missing)))


@pytest.mark.parametrize("content", [b"", b"not a checkpoint at all\n", b"PK\x03\x04garbage"])
def test_corrupt_weights_name_the_file(cfg, tmp_path, content):
    corrupt = tmp_path / "best.pt"
    corrupt.write_bytes(content)
    with pytest.raises(WeightsError, match=str(corrupt)):
        load_detector(corrupt)
    with pytest.raises(WeightsError, match=str(corrupt)):
        build_model(dataclasses.replace(cfg.detector, weights=str(corrupt)))


def test_import_refuses_an_online_ultralytics(monkeypatch):
    import ultralytics.utils as utils

    import_ultralytics()
    monkeypatch.setattr(utils, "AUTOINSTALL", True)
    with pytest.raises(RuntimeError, match="offline"):
        import_ultralytics()
