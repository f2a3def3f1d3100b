# Paper Table 4: ALE/Pong-v5, 4 models x 5 seeds of 1.5M steps, t-tests against Mamba-DQN. One clip,
# the authors' Pong value 1.0 (their clip study was on highway; add 0.5 and 0.1 here to widen it).
# GPU recommended: mdqn sweep experiments/configs/table4_pong.yaml --set run.device=cuda
sweep:
  name: table4_pong
  base: pong.yaml
  models: [mamba, lstm, transformer, dqn]
  clips: [1.0]
  seeds: [0, 1, 2, 3, 4]
  variants: [full]
  baselines: [random]       # constant-action rows (6 actions x 5 seeds x 1.5M steps) add nothing in Pong: they lose 21-0
  reference: {model: mamba, clip: 1.0}
