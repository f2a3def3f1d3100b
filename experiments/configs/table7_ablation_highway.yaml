# Paper Table 7: ablations of Mamba-DQN on highway-fast-v0 (full, no PER, encoder removed), clip 0.5;
# last_state added beyond the paper's highway table (the paper runs it on Pong, Table 5).
sweep:
  name: table7_ablation_highway
  base: highway.yaml
  models: [mamba]
  variants: [full, no_per, no_encoder, last_state]
  clips: [0.5]
  seeds: [0, 1, 2, 3, 4]
  reference: {model: mamba, clip: 0.5, variant: full}
