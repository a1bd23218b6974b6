# What each job asks a cluster scheduler for beyond its threads (set on each rule): memory (mem_mb),
# a time limit (runtime, minutes) and, on a GPU, the GPU (gpu). All follow the config, the times
# and memory from those measured on the 2-core reference machine (docs/performance.md), so that
# profiles/slurm needs no edit per job and config/paper.yaml asks for more than the study. A local
# run ignores them (no --resources caps mem_mb, runtime or gpu there).
#
# A GPU is asked for where the config's device names one (cuda, cuda:N), by every job that runs
# torch: the detector's training, its box noise and Fig. 9, the TD3 trainings, and the rollouts
# and videos that fly TD3 or the detector (`gpu_ask`). snakemake-executor-plugin-slurm passes
# gpu=1 on as sbatch --gpus=1. Planning reads the configured name alone (vtd3.device), so a dry
# run on a login node without a GPU plans a cuda study; device auto asks for none (on a cluster,
# set device: cuda). The export to OpenVINO or ONNX is a CPU job (vtd3.perception.export).
import math
import re

from vtd3.device import asks_for_gpu  # noqa: E402
from vtd3.sim.trajectories import CarPath  # noqa: E402

# A cluster node may be slower or busier than the reference machine: a time limit is this many
# times the measured time plus a start-up allowance (imports, model loading, a slow file system),
# and each retry (the profile's `retries`) multiplies time and memory by its attempt number.
TIME_MARGIN = 3.0
START_S = 600.0
MEM_MARGIN = 1.5
# Measured on the reference machine (docs/performance.md and benchmarks/): one control step's
# physics and PX4 cascade, one 640 x 360 render, one YOLOv8n detection at 416 px plus BoT-SORT,
# one TD3 gradient step (2 x 64 networks, batch 64), one rendered dataset image, and one YOLOv8n
# training image (an epoch of 360 images at 416 px, batch 16, took 30.7 s with validation on 2
# threads).
PHYSICS_S = 0.009
RENDER_S = 0.038
DETECT_S = 0.044
GRADIENT_S = 0.003
DATASET_IMAGE_S = 0.22
TRAIN_IMAGE_S = 0.085
# One rollout video frame of one run: its camera view and plan view drawn (OpenCV) and encoded
# (x264 veryfast, crf 28), for a 640 x 360 camera (benchmarks/video.py).
VIDEO_FRAME_S = 0.030
# Python, torch, PyBullet and ultralytics loaded (MB), and what a YOLOv8n training at 416 px adds
# per image of its batch: 2.5 GB resident for batch 16.
BASE_MB = 1500
TRAIN_IMAGE_MB = 65
# A YOLOv8 size against YOLOv8n: compute (ultralytics' GFLOPs) and activation memory. An unknown
# model yaml is taken as the largest.
YOLO_SCALES = {"n": (1.0, 1.0), "s": (3.3, 1.5), "m": (9.1, 2.5), "l": (19.0, 4.0),
               "x": (29.6, 5.0)}
# A GPU's times, NOT MEASURED (no GPU was available to this project); the paper gives only its
# loop's detection-to-action time, about 0.05 s for YOLOv8l at 640 px on an RTX 4070 Ti Super.
# Assumed, on the safe side: the detector's training and its passes over the dataset run
# GPU_SPEEDUP times the reference CPU's pace (a GPU is usually far faster at convolutions; the
# training's data loading stays on one CPU thread, workers=0); one detection in the loop, at
# batch 1, takes at least GPU_DETECT_S, its launch and copy latency; a TD3 gradient step of the
# 2 x 64 networks takes GPU_GRADIENT_S, twice the CPU's, since kernels this small cost more to
# launch than to run. A limit that proves short is doubled by the profile's retry.
GPU = asks_for_gpu(CFG.device)
GPU_SPEEDUP = 10.0
GPU_DETECT_S = 0.010
GPU_GRADIENT_S = 2 * GRADIENT_S


def gpu_ask(controllers, perception):
    """The gpu resource of a job that flies `controllers` with `perception`: 1 on a GPU where it
    runs torch (TD3, or the detector: on a GPU it runs best.pt, config check_device), else
    None, which leaves the resource out."""
    runs_torch = (any(c in TD3_CONTROLLERS for c in controllers)
                  or perception in DETECTOR_PERCEPTIONS)
    return 1 if GPU and runs_torch else None


def torch_gpu(wildcards):
    """The gpu resource of a job that always runs torch (a training, a detector pass)."""
    return 1 if GPU else None


def rollout_gpu(wildcards):
    return gpu_ask([wildcards.controller], CFG.perception)


def ablation_rollout_gpu(wildcards):
    return gpu_ask([wildcards.controller], wildcards.perception)


def _yolo_scale():
    """(compute, memory) of the configured detector model against YOLOv8n at 416 px."""
    found = re.match(r"yolov?\d+([nsmlx])\b", Path(CFG.detector.model).stem)
    compute, memory = YOLO_SCALES[found.group(1) if found else "x"]
    pixels = (CFG.detector.imgsz / 416) ** 2
    return compute * pixels, memory * pixels


def _frame_pixels():
    """Camera pixels against the 640 x 360 frames the render time was measured on."""
    return CFG.camera.width * CFG.camera.height / (640 * 360)


def _detect_s():
    """One detection in the loop of the configured detector, on the CPU or the GPU."""
    cpu = DETECT_S * _yolo_scale()[0]
    return max(cpu / GPU_SPEEDUP, GPU_DETECT_S) if GPU else cpu


def _perception_step_s(perception):
    """One closed-loop step's perception: a render, plus YOLO and BoT-SORT for yolo (yolo_raw,
    without BoT-SORT, is given the same: a bound, BoT-SORT being a fraction of DETECT_S)."""
    detect = _detect_s() if perception in DETECTOR_PERCEPTIONS else 0.0
    return RENDER_S * _frame_pixels() + detect


def _gpu_pace(seconds):
    """A detector training or pass of `seconds` on the reference CPU, on the configured device."""
    return seconds / GPU_SPEEDUP if GPU else seconds


def _minutes(seconds, attempt):
    return math.ceil((START_S + TIME_MARGIN * seconds) * attempt / 60)


def _mem(mb, attempt):
    return math.ceil(MEM_MARGIN * mb * attempt / 100) * 100


def dataset_runtime(wildcards, attempt):
    return _minutes(CFG.dataset.images * DATASET_IMAGE_S * _frame_pixels(), attempt)


def detector_runtime(wildcards, attempt):
    epochs = CFG.detector.epochs * CFG.dataset.images * TRAIN_IMAGE_S * _yolo_scale()[0]
    return _minutes(_gpu_pace(epochs), attempt)


def detector_mem_mb(wildcards, attempt):
    return _mem(BASE_MB + TRAIN_IMAGE_MB * CFG.detector.batch * _yolo_scale()[1], attempt)


def detection_runtime(wildcards, attempt):
    """A pass of the trained detector over the dataset (box noise, Fig. 9)."""
    return _minutes(_gpu_pace(CFG.dataset.images * DETECT_S * _yolo_scale()[0]), attempt)


def td3_runtime(wildcards, attempt):
    recipe = RECIPES[wildcards.td3]
    td3 = recipe.td3
    gradient = GPU_GRADIENT_S if GPU else GRADIENT_S
    step = PHYSICS_S + gradient * td3.gradient_steps / td3.train_freq
    if recipe.env.box == "perception":
        step += _perception_step_s(CFG.perception)
    return _minutes(td3.total_steps * step, attempt)


def rollout_steps(trajectory):
    """Control steps of one rollout on `trajectory`, as src/vtd3/loop/rollout.py counts them."""
    duration = CarPath(CFG.trajectories[trajectory], CFG.vehicle).duration
    return math.ceil((duration + CFG.sim.end_hold_s) / CFG.sim.control_period_s)


def _rollout_minutes(trajectory, perception, attempt):
    step = PHYSICS_S + _perception_step_s(perception)
    return _minutes(rollout_steps(trajectory) * step, attempt)


def rollout_runtime(wildcards, attempt):
    return _rollout_minutes(wildcards.trajectory, CFG.perception, attempt)


def ablation_rollout_runtime(wildcards, attempt):
    """A rollout of the perception ablation, under its own perception."""
    return _rollout_minutes(wildcards.trajectory, wildcards.perception, attempt)


def video_runtime(wildcards, attempt, runs):
    """`runs` rollouts replayed in lockstep, each step drawn and encoded."""
    step = PHYSICS_S + _perception_step_s(CFG.perception) + VIDEO_FRAME_S * _frame_pixels()
    return _minutes(runs * rollout_steps(wildcards.trajectory) * step, attempt)


def job_mem_mb(wildcards, attempt):
    """A job that loads the libraries, a policy or the detector, and small tables or frames."""
    return _mem(BASE_MB, attempt)


def light_runtime(wildcards, attempt):
    """Figures, metrics, tables and the report: seconds on the reference machine."""
    return _minutes(0, attempt)


def tuning_steps():
    """Control steps of one PD tuning rollout, for the most legs a tuning path can have."""
    legs, vehicle = CFG.pd_search.legs, CFG.vehicle
    duration = legs * vehicle.segment_s + (legs - 1) * vehicle.pause_s
    return math.ceil((duration + CFG.sim.end_hold_s) / CFG.sim.control_period_s)


def tune_pd_runtime(wildcards, attempt):
    """The PD search: trials x paths tuning rollouts, each step its physics (projected boxes)
    or its physics and a render (oracle)."""
    search = CFG.pd_search
    step = PHYSICS_S + (RENDER_S * _frame_pixels() if search.perception == "oracle" else 0.0)
    return _minutes(search.trials * search.paths * tuning_steps() * step, attempt)


def front_point_runtime(wildcards, attempt):
    """One member of a front (PD's or a PI's): a rollout on every evaluation trajectory with the
    perception."""
    step = PHYSICS_S + _perception_step_s(CFG.perception)
    return _minutes(sum(rollout_steps(t) for t in TRAJECTORIES) * step, attempt)
