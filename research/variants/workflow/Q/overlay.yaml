controllers: [pd, td3]
