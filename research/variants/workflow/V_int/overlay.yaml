controllers: [pd, td3]
heldout: []
td3:
  observe_integral: 0.9
