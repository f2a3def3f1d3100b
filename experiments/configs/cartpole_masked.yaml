# Stateless CartPole: CartPole-v1 with masked_velocity (the agent sees cart position and pole
# angle only), so a policy must infer both velocities from its T = 8 observations. Every registered
# sequence encoder against the plain DQN, which sees one observation; 3 seeds of 30k steps each.
# Not a paper table: the memory task of docs/results/cartpole_masked.
sweep:
  name: cartpole_masked
  base: cartpole.yaml
  models: [mamba, lstm, gru, transformer, dqn]
  clips: [10.0]
  seeds: [0, 1, 2]
  variants: [full]
  reference: {model: dqn, clip: 10.0}
  set: [env.options.masked_velocity=true, run.total_steps=30000, run.eval_every=0, run.eval_episodes=10,
        run.checkpoint_every=10000, agent.eps_decay_steps=9000]
