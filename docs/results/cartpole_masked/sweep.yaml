sweep:
  name: cartpole_masked
  base: /work/main/experiments/configs/cartpole.yaml
  out_dir: /tmp/cpm
  models: [mamba, lstm, gru, transformer, dqn]
  variants: [full]
  clips: [10]
  seeds: [0, 1, 2]
  set: [env.options.masked_velocity=true, run.total_steps=30000, run.eval_every=0, run.eval_episodes=10, run.checkpoint_every=10000, agent.eps_decay_steps=9000, run.threads=1]
  baselines: []
  reference:
    model: dqn
    clip: 10
    variant: full
