# Latent Mamba-DQN on ALE/Pong-v5 (the real ALE emulator and ROM, envs/atari) with the authors' code
# settings (train_pong.py; shared specs C.5): T = 4 single 84x84 grayscale frames, Nature CNN per
# frame -> 128, AdamW 1e-4 amsgrad, buffer 50k, batch 32, target every 10k, eps over 900k, 1.5M steps.
# Needs a build with an ALE backend (configure summary: "ALE (Pong) yes"); meant for a GPU:
#   mdqn train experiments/configs/pong.yaml --set run.device=cuda
run:
  name: pong
  total_steps: 1500000
  seed: 0
  eval_every: 150000
  eval_episodes: 3
  checkpoint_every: 50000
  summary_from_step: 10000   # per-run score: mean smoothed return over steps 10k..1.5M
env:
  id: ALE/Pong-v5            # frameskip 4, sticky actions 0.25, 108k-frame cap; no max-pool, no noop starts
  options:
    grayscale_obs: true      # cv2 RGB2GRAY, as Gymnasium 0.29's GrayScaleObservation
    screen_size: 84          # cv2 INTER_AREA, as ResizeObservation
model:
  encoder: mamba
  d_model: 128
  embedding: {kind: nature_cnn}
  mamba: {d_state: 32, d_conv: 4, expand: 2}
  head_hidden: [128, 128]    # authors' head: 128 -> 128 -> 128 -> 6 (ReLU)
replay:
  capacity: 50000
  sampler: prioritized
  alpha: 0.6
  beta0: 0.4
  priority_eps: 1.0e-6
  obs_dtype: uint8           # each 84x84 frame stored once, as bytes
agent:
  sequence_length: 4
  gamma: 0.99
  optimizer: adamw
  lr: 1.0e-4
  amsgrad: true
  batch_size: 32
  grad_clip: 1.0
  learning_starts: 10000     # authors: train once the buffer holds 10k transitions
  train_freq: 1
  gradient_steps: 1
  target_update: 10000
  eps_start: 1.0
  eps_end: 0.01
  eps_decay_steps: 900000
