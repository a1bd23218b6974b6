# Table 2's second reading (issue 30/31): MAX_STEPS 2000 and the stages 1000/500/500 counted in
# episodes of env.relocate_steps (100) steps, as Fig. 10's axis reads; Explore_noise_decay 0.998
# per episode (0.998 ** (1/100) per step). Everything else config/paper.yaml's, on the fast path
# (projected boxes with the detector's fitted error), and Table 2's 500 samples x 64 per update
# seen in batches of 512 (500 * 64 / 512 = 62.5 -> 63 gradient steps).
env:
  box: projected
  box_noise: detector
  moving_fraction: 0.0
td3:
  random_steps: 100000
  noise_steps: 50000
  policy_steps: 50000
  noise_decay: 0.99997998
  batch_size: 512
  gradient_steps: 63
  observe_command: false
  observe_previous_state: false
  observe_base_command: false
  observe_integral: null
  privileged_critic: false
  frame_stack: 1
  action: absolute
  caps_temporal: 0.0
  caps_spatial: 0.0
reward:
  form: paper
  near_s1: 0.015
  near_s2: 0.02
  still_speed: 0.1
  stability_axes: any
  weights: [100.0, 0.1, 0.2]
  lost_target: -50.0
