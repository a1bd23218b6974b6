controllers: [pd, td3]
heldout: []
reward:
  change_of: velocity
  change_weights: [4.0, 1.0]
  lost_target: -750.0
