# Overlay with the paper's own recipe and sizes, for a GPU or a cluster (README, "On a
# cluster"): merged on config/config.yaml, it puts back every choice the study made for a 2-core
# CPU where the paper states its own.
#   snakemake --cores 8 --configfile config/paper.yaml
# The paper's comparison: its PD (hand gains) against TD3 on its four trajectories; the searched
# PD and the held-out trajectories are the study's additions (README).
controllers: [pd, td3]
heldout: []
camera:
  width: 1280
  height: 720
# Section 4.1.2: YOLOv8l at 640 px for 300 epochs, batch 4. From scratch here (nothing is
# downloaded): name COCO weights you own in detector.weights, as the paper started from them.
detector:
  model: yolov8l.yaml
  imgsz: 640
  epochs: 300
  batch: 4
  nbs: 64
  # The paper ran YOLOv8 in PyTorch (on a GPU); the study runs an OpenVINO export on the CPU.
  runtime: torch
  precision: fp32
# BoT-SORT's global motion compensation at its own (and ultralytics') downscale of 2.
tracker:
  gmc_downscale: 2
# Section 4.2.1: every training frame rendered and seen by YOLOv8 + BoT-SORT, the car parked.
env:
  box: perception
  moving_fraction: 0.0
# Table 2: MAX_STEPS 2000 = RANDOM_STEPS 1000 + TD3_NOISE_STEPS 500 + TD3_STEPS 500, the paper's
# state (s1, s2) alone, and the actor loss of TD3 alone.
td3:
  random_steps: 1000
  noise_steps: 500
  policy_steps: 500
  gradient_steps: 500
  observe_command: false
  observe_previous_state: false
  observe_base_command: false
  observe_integral: null
  privileged_critic: false
  frame_stack: 1
  action: absolute
  caps_temporal: 0.0
  caps_spatial: 0.0
# Eqs. (9)-(12) with their thresholds, and the weights that suit them (config/schema.yaml).
reward:
  form: paper
  near_s1: 0.015
  near_s2: 0.02
  still_speed: 0.1
  stability_axes: any
  weights: [100.0, 0.1, 0.2]
  lost_target: -50.0
