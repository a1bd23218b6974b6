controllers: [pd, td3]
heldout: []
reward:
  form: privileged
  lost_target: -375.0
