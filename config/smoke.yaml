# Overlay for CI and the test suite: the same DAG as config.yaml, tiny. Use it with
#   snakemake --cores 2 --configfile config/smoke.yaml
seeds: [0]
camera:
  width: 320
  height: 180
# A 24-image dataset and one epoch at 160 px: the stages run end to end in seconds (one epoch
# detects nothing yet; the full config meets the quality bar).
dataset:
  images: 24
detector:
  epochs: 1
  batch: 8
  imgsz: 160
  warmup_epochs: 0
# A one-epoch detector sees no car, so the smoke loop uses the ground-truth box; YOLO + BoT-SORT
# in the loop is tested in tests/test_tracker.py and used by the full config.
perception: oracle
# One PD | TD3 video, of the shortest trajectory: each replays two rollouts (docs/study.md, Rollout
# videos).
report:
  videos: [triangular]
# TD3 on the training fast path, as the full config, with exact boxes: a one-epoch detector
# finds no car to fit its box noise on, so CAPS' spatial noise, for the variants and tests that
# turn CAPS on, is given here.
env:
  box_noise: none
# TD3: 200 steps (100 random, 50 noisy, 50 pure policy), 4 updates of 50 gradient steps: the
# training job runs in seconds; the policy is not expected to track yet.
td3:
  random_steps: 100
  noise_steps: 50
  policy_steps: 50
  gradient_steps: 50
  caps_sigma: [0.01, 0.03]
# The paper's TD3 on its own rendered frames as config/paper.yaml trains it, in 200 steps.
td3_paper:
  recipe: config/smoke_td3_paper.yaml
# The PD search in 3 trials on one single-leg tuning path (seconds), and one held-out
# trajectory, the short one with a wall: the smoke DAG covers tune_pd, pd_tuned and heldout.
controllers: [pd, pd_tuned, td3, td3_paper]
pd_search:
  trials: 3
  paths: 1
  legs: 1
heldout: [polyline]
# PD's front of two members: the hand gains and a stiffer PD.
pd_front:
  kp: [20.0, 40.0]
  beta: [0.0]
