# Overlay with the paper's own sizes (Table 2, YOLOv8l, 1280x720, 300 epochs), for a GPU:
#   snakemake --cores 8 --configfile config/paper.yaml
camera:
  width: 1280
  height: 720
# Table 2: MAX_STEPS 2000 = RANDOM_STEPS 1000 + TD3_NOISE_STEPS 500 + TD3_STEPS 500, and the
# paper's state (s1, s2) alone.
td3:
  random_steps: 1000
  noise_steps: 500
  policy_steps: 500
  observe_command: false
# Eq. (12)'s thresholds, with the weights that suit them (config/schema.yaml).
reward:
  near_s1: 0.015
  near_s2: 0.02
  still_speed: 0.1
  stability_axes: any
  weights: [100.0, 0.1, 0.2]
  lost_target: -50.0
