# The full study, sized for a 2-core CPU. Only the study's choices are here; every other key takes
# its default from config/schema.yaml. Overlays: config/smoke.yaml (CI), config/paper.yaml (GPU).
# Five seeds: the tables pair PD's and TD3's runs by seed for the bootstrap intervals.
seeds: [0, 1, 2, 3, 4]
# pd: the paper-style PD with hand gains; td3: the study's TD3 (below); td3_paper: TD3 trained as
# the paper writes it (td3_paper.recipe, config/paper.yaml's td3, reward and env), on the same
# seeds, loop and detector. Each is compared with PD's whole front (pd_front, matched.csv), which
# is every tuned PD of its family at once; pd_tuned (a TPE search bounded by the hand PD's
# jitter) kept the hand gains in the last published run, so it is not flown by default.
controllers: [pd, td3, td3_paper]
evaluate: [triangular, square, sawtooth, square_wave]
# Rolled out for generalisation only: neither the TD3 training nor the PD search sees them.
heldout: [circle, polyline]
# Frames at the detector's input size (detector.imgsz 416): YOLO letterboxes a 640 x 360 frame
# (the schema's default; the paper's 1280 x 720) to 416 x 234 before it reads it, so the larger
# frame costs TinyRenderer about twice the time for pixels nobody reads. PD with YOLO flies the
# same at both sizes (docs/study.md, "Choices for a 2-core CPU"); the dataset renders at this size too.
# Not smaller: at 320 x 180 with a 320 px detector PD holds the distance worse (the triangle's
# Ydif 51 % up; docs/performance.md).
camera:
  width: 416
  height: 234
# The detector runs as an OpenVINO int8 model (nncf, calibrated on the train split at the loop's
# letterbox): 17.5 ms a detection on one core against fp32's 28.6, val mAP within 0.003 of
# best.pt's (the export job refuses more than 0.01; docs/performance.md). On a CPU with VNNI
# the weights keep the full 8-bit range (nncf's overflow fix is for CPUs without it).
detector:
  precision: int8
# The paper's pipeline in the loop of every TD3 training and every rollout: YOLOv8 + BoT-SORT
# (the schema's default, oracle, is the ground-truth box the tests use).
perception: yolo
# TD3 as the study trains it (docs/td3.md measures each ingredient against the paper's recipe and
# tells how this one was chosen). Boxes projected, not rendered, with the detector's fitted box
# error: a training step costs its physics alone. Cars driving in half the episodes, as the
# evaluation's cars drive (the paper's are parked). The dense reward, paid on every step for the
# error and the change of command. The actor's output a correction of at most half of Max to the
# hand PD's command for the same state (td3.action residual), so a zero output flies PD; smoothed by
# CAPS (temporal 0.1, spatial 1.0); the previous command observed. 10000 steps, four gradient steps
# per step collected. The residual makes it PD with a learnt correction, not the paper's end-to-end
# policy, and the report says so first; it lists every change from the paper
# (paper/departures.yaml), and config/paper.yaml puts the paper's recipe back.
env:
  box: projected
  box_noise: detector
  moving_fraction: 0.5
td3:
  random_steps: 2000
  noise_steps: 4000
  policy_steps: 4000
  gradient_steps: 200
  observe_command: true
  action: residual
  max_residual: 0.5
  caps_temporal: 0.1
  caps_spatial: 1.0
reward:
  form: dense
  near_s1: 0.05
  near_s2: 0.1
  still_speed: 0.5
  stability_axes: each
  weights: [100.0, 0.1, 1.0]
  lost_target: -250.0

# Fig. 11. Each pair of waypoints is one 16.5 s segment (accelerate, cruise, decelerate), then a
# 2 s stop while the car turns. Legs are 40-60 m so that the car's top speed (4.6-5.6 m/s) stays
# under the drone's 6 m/s.
trajectories:
  triangular:
    waypoints: [[30, 100], [60, 150], [90, 100], [30, 100]]
  square:
    waypoints: [[30, 100], [80, 100], [80, 150], [30, 150], [30, 100]]
  sawtooth:
    waypoints: [[30, 100], [70, 140], [70, 100], [110, 140], [110, 100], [150, 140], [150, 100]]
  square_wave:
    waypoints: [[30, 100], [80, 100], [80, 150], [130, 150], [130, 100], [180, 100]]
    # Paper: walls at (55, 95), (105, 145), (155, 105). The third stands 5 m behind the car's
    # y = 100 leg, where it can hide nothing from a drone 40 m behind; it is moved to y = 95,
    # mirroring the first wall (a departure listed in the report).
    walls:
      - {x: 55, y: 95}
      - {x: 105, y: 145}
      - {x: 155, y: 95}
  # Held-out (not the paper's). A closed, circle-like path: a regular 10-gon of radius 60 m
  # about (78, 136) through the start, driven clockwise; 37.1 m legs (2.97 m/s at cruise) and
  # turns of 36 deg, where the paper's paths turn by 90 or more.
  circle:
    waypoints: [[30, 100], [18, 135.1], [28.9, 170.5], [58.6, 192.8], [95.7, 193.3],
                [126, 172], [138, 136.9], [127.1, 101.5], [97.4, 79.2], [60.3, 78.7], [30, 100]]
  # Held-out: a seeded random polyline, vtd3.analysis.pd_search.random_path(
  # numpy.random.default_rng(0), (30, 100), legs=4, leg_length=(25, 65), max_turn_deg=120,
  # heading_deg=(0, 90)) rounded to 0.1 m (tests/test_heldout.py draws it again): legs of 36, 26,
  # 62 and 54 m (2.1 to 5.0 m/s). One wall stands 6 m on the drone's side of the third leg's
  # middle, where it hides the car as the square wave's walls do.
  polyline:
    waypoints: [[30, 100], [49.3, 130.1], [64.8, 109.7], [121.7, 133.1], [158, 173.3]]
    walls:
      - {x: 93, y: 115.4}
