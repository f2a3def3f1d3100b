# Mamba-DQN on CartPole-v1: a single-run preset with the usual DQN settings for CartPole (not a paper
# setting). 100k env steps; epsilon falls to 0.05 over the first 30%. The memory variant is one option
# away: `--set env.options.masked_velocity=true` hides both velocities, so the policy must infer them
# from the T = 8 observations the encoder sees (`--set model.encoder=dqn` cannot: it sees one).
run:
  name: cartpole
  total_steps: 100000
  seed: 0
  eval_every: 10000
  eval_episodes: 10
  checkpoint_every: 10000
env:
  id: CartPole-v1
model:
  encoder: mamba
  d_model: 64
  embedding: {kind: mlp, hidden: [64]}
  head_hidden: [64]
  mamba: {d_state: 16, d_conv: 4, expand: 2}
replay:
  capacity: 50000
  sampler: prioritized
  bootstrap_truncated: true   # the 500-step limit is a time limit, not a failure
agent:
  sequence_length: 8
  gamma: 0.99
  optimizer: adam
  lr: 2.5e-4
  batch_size: 64
  grad_clip: 10.0
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 1
  target_update: 500
  double_dqn: true
  eps_start: 1.0
  eps_end: 0.05
  eps_decay_steps: 30000
