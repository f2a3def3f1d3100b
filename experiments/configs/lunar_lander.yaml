# Latent Mamba-DQN on LunarLander-v3 with the authors' code settings (train(lunar).py; specs C.5). The paper
# text says LunarLander reuses the highway hyperparameters; the code does not, and we follow the code
# (docs/reproducing.md).
run:
  name: lunar_lander
  total_steps: 200000
  seed: 0
  eval_every: 20000
  eval_episodes: 10
  checkpoint_every: 20000
  summary_from_step: 10000   # per-run score: mean smoothed return over steps 10k..200k
env:
  id: LunarLander-v3
model:
  encoder: mamba
  d_model: 128
  embedding: {kind: mlp, hidden: [256]}
  mamba: {d_state: 64, d_conv: 4, expand: 2}
replay:
  capacity: 100000
  sampler: prioritized
  alpha: 0.6
  beta0: 0.4
  priority_eps: 1.0e-6
  clip_priority_td: true     # |delta| clipped at 1 before computing priorities (authors' LunarLander)
agent:
  sequence_length: 10
  gamma: 0.99
  optimizer: adamw
  lr: 1.0e-4
  batch_size: 64
  grad_clip: 1.0
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 1
  target_update: 1000
  eps_start: 1.0
  eps_end: 0.01
  eps_decay_steps: 140000
