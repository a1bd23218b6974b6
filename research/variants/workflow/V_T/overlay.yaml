controllers: [pd, td3]
heldout: []
td3:
  observe_previous_state: true
  observe_base_command: true
  caps_on: command
