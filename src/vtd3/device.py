"""Where a job's torch work runs (the config's `device`) and on how many threads.

`device` names auto, cpu, cuda or cuda:N (config/schema.yaml). Two sides read it:

- Planning (the Snakefile, workflow/rules/resources.smk) reads the configured name only, with
  `asks_for_gpu`: cuda and cuda:N ask the scheduler for a GPU, auto and cpu do not. A dry run on
  a cluster's login node, which has no GPU, therefore plans a cuda study without touching CUDA.
  `auto` asks for no GPU because the planner cannot know where a job will land: on a cluster,
  set device: cuda.
- A job resolves the name to a torch device with `torch_device`, on the host that runs it: auto
  is the first CUDA GPU where torch sees one, else the CPU; an explicit cuda where torch sees no
  GPU stops the job at its start with a ConfigError naming `device`, before any work.

What takes the device: the detector's training and validation and its in-the-loop inference
(vtd3.perception.detector, .tracker, .box_noise, Fig. 9), TD3's training and the policy in
rollouts (vtd3.rl.training, vtd3.control.td3). detector.runtime openvino and onnx are CPU
runtimes (vtd3.perception.export): their export and its inference run on the CPU whatever the
device, and an explicit cuda with either is refused by the config check (`check_device`).

`use_cores` sizes a job's thread pools to the cores Snakemake granted it (`snakemake.threads`).
"""

from __future__ import annotations

import sys

from vtd3.config.errors import ConfigError


def asks_for_gpu(name: str) -> bool:
    """Whether the configured `device` name asks for a GPU (cuda, cuda:N): the planning side's
    question, answered from the name alone, on any host."""
    return name.startswith("cuda")


def torch_device(name: str) -> str:
    """The torch device of the configured `device` name on this host: "cpu" or "cuda:N".

    auto is "cuda:0" where torch sees a CUDA GPU, else "cpu"; cuda is "cuda:0". A cuda or cuda:N
    that this host cannot run raises ConfigError naming `device`. A resolved name resolves to
    itself, so a function may be handed either. "cpu" never imports torch."""
    if name == "cpu":
        return "cpu"
    import torch

    if name == "auto":
        return "cuda:0" if torch.cuda.is_available() else "cpu"
    if not asks_for_gpu(name):
        raise ConfigError(f"invalid config at 'device': {name!r} is not one of auto, cpu, cuda, "
                          "cuda:N")
    index = int(name.partition(":")[2] or 0)
    if not torch.cuda.is_available():
        build = f"CUDA {torch.version.cuda}" if torch.version.cuda else "no CUDA (a CPU build)"
        raise ConfigError(
            f"invalid config at 'device': {name!r} needs a CUDA GPU, and torch {torch.__version__}"
            f" ({build}) sees none on this host; use device: auto or cpu")
    count = torch.cuda.device_count()
    if index >= count:
        raise ConfigError(f"invalid config at 'device': {name!r} names GPU {index}, and torch "
                          f"sees {count} on this host (cuda:0 to cuda:{count - 1})")
    return f"cuda:{index}"


def use_cores(threads: int) -> None:
    """Size this job's thread pools to the `threads` cores it was granted: OpenCV's, and torch's
    intra-op pool where the job has imported torch. A job that imports torch later starts it at
    OMP_NUM_THREADS, which Snakemake sets to the same number for every job; the detectors put
    the number back after ultralytics changes it (vtd3.perception.detector.set_threads). An
    import of ultralytics after this call turns OpenCV's pool off (ultralytics/utils), which
    stays within the job's cores; the OpenCV operations of the loop (BoT-SORT's motion
    compensation, the letterbox) give the same numbers on any count."""
    import cv2

    cv2.setNumThreads(threads)
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(threads)
