# One run, three rows of the variant table: td3 = V_b128 (budget), td3_paper = E2000 (Table 2's
# 2000-episode reading, end to end), pi = the PI front's pick (kp 40 both, ki 15 in x, 2 in y).
controllers: [pd, pi, td3, td3_paper]
heldout: []
td3:
  batch_size: 128
  gradient_steps: 100
td3_paper:
  recipe: variants/E2000_recipe.yaml
pi:
  kp: [40.0, 40.0]
  ki: [15.0, 2.0]
