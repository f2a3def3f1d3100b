# Paper Table 2: highway-fast-v0, 4 models x 3 gradient clips x 5 seeds = 60 runs of 20k steps,
# t-tests against Mamba-DQN with clip 0.5. Run: mdqn sweep experiments/configs/table2_highway.yaml -j 2
sweep:
  name: table2_highway
  base: highway.yaml
  models: [mamba, lstm, transformer, dqn]
  clips: [1.0, 0.5, 0.1]
  seeds: [0, 1, 2, 3, 4]
  variants: [full]
  baselines: [random, constant]
  reference: {model: mamba, clip: 0.5}
