# The TD3 variants of the README's table, each config/config.yaml with `set` merged on top, one
# ingredient added per row (issue 11). Run: python benchmarks/td3_variant.py --variants THIS.
- name: A_fast_path
  set: {}
- name: B_moving
  set: {env: {moving_fraction: 0.5}}
- name: C_moving_dense
  set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0}}
- name: D_moving_dense_caps
  set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
        td3: {caps_temporal: 0.5, caps_spatial: 0.5}}
