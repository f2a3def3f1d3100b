# Latent Mamba-DQN on highway-fast-v0 with the authors' code settings (docs/reproducing.md says where
# they differ from the paper's text: T = 8 here, 10 in the paper). Sweeps swap model.encoder and grad_clip.
run:
  name: highway
  total_steps: 20000
  seed: 0
  eval_every: 5000
  eval_episodes: 5
  summary_from_step: 200   # the paper's per-run score: mean smoothed return over steps 200..20000
env:
  id: highway-fast-v0
model:
  encoder: mamba
  d_model: 128
  embedding: {kind: mlp, hidden: [256]}
  mamba: {d_state: 32, d_conv: 4, expand: 2}
replay:
  capacity: 10000
  sampler: prioritized
  alpha: 0.6
  beta0: 0.4
  priority_eps: 1.0e-6
agent:
  sequence_length: 8
  gamma: 0.8
  optimizer: adamw
  lr: 5.0e-4
  batch_size: 64
  grad_clip: 0.5
  learning_starts: 200
  train_freq: 1
  gradient_steps: 1
  target_update: 50
  eps_start: 1.0
  eps_end: 0.01
  eps_decay_steps: 14000
