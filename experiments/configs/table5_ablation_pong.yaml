# Paper Table 5: ablations of Mamba-DQN on ALE/Pong-v5 (full, no PER, encoder removed, last-state
# buffer), clip 1.0, 5 seeds of 1.5M steps. GPU recommended.
sweep:
  name: table5_ablation_pong
  base: pong.yaml
  models: [mamba]
  variants: [full, no_per, no_encoder, last_state]
  clips: [1.0]
  seeds: [0, 1, 2, 3, 4]
  reference: {model: mamba, clip: 1.0, variant: full}
