# td3_paper's recipe in the smoke config (config/smoke.yaml): config/paper.yaml's td3, reward and
# env, with 200 training steps (100 random, 50 noisy, 50 pure policy) and 2 updates of 50
# gradient steps, so that the smoke DAG trains it on rendered frames in seconds.
env:
  box: perception
  moving_fraction: 0.0
td3:
  random_steps: 100
  noise_steps: 50
  policy_steps: 50
  gradient_steps: 50
  observe_command: false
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
