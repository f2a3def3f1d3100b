# Paper Table 3: LunarLander-v3, 4 models x 3 gradient clips x 5 seeds of 200k steps, t-tests against
# Mamba-DQN with clip 1.0.
sweep:
  name: table3_lunar
  base: lunar_lander.yaml
  models: [mamba, lstm, transformer, dqn]
  clips: [1.0, 0.5, 0.1]
  seeds: [0, 1, 2, 3, 4]
  variants: [full]
  baselines: [random, constant]
  reference: {model: mamba, clip: 1.0}
