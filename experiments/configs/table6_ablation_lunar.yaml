# Paper Table 6: ablations of Mamba-DQN on LunarLander-v3 (full, no PER, encoder removed), clip 1.0.
sweep:
  name: table6_ablation_lunar
  base: lunar_lander.yaml
  models: [mamba]
  variants: [full, no_per, no_encoder]
  clips: [1.0]
  seeds: [0, 1, 2, 3, 4]
  reference: {model: mamba, clip: 1.0, variant: full}
