run:
  name: LunarLander-v3__lstm__full__clip1__seed1
  out_dir: /tmp/sweep-runs/table3_lunar/runs
  total_steps: 200000
  seed: 1
  device: cuda
  cuda_graph: true
  threads: 2
  eval_every: 20000
  eval_episodes: 10
  checkpoint_every: 10000
  tensorboard: true
  smoothing: 0.90000000000000002
  summary_from_step: 10000
  summary_to_step: 0
  baseline_policy: ""
  variant: full
env:
  id: LunarLander-v3
  options:
    {}
model:
  encoder: lstm
  d_model: 128
  head_hidden: []
  dueling: false
  embedding:
    kind: mlp
    hidden: [256]
  mamba:
    d_state: 64
    d_conv: 4
    expand: 2
    dt_rank: 0
    dt_min: 0.001
    dt_max: 0.10000000000000001
    dt_init_floor: 0.0001
    conv_bias: true
    bias: false
    n_layers: 1
  lstm:
    hidden: 0
    num_layers: 1
  transformer:
    n_layers: 2
    n_heads: 8
    ffn_mult: 4
    dropout: 0
    pre_ln: false
replay:
  capacity: 100000
  sampler: prioritized
  storage: sequence
  padding: repeat
  alpha: 0.59999999999999998
  beta0: 0.40000000000000002
  priority_eps: 9.9999999999999995e-07
  clip_priority_td: true
  weight_norm: batch_max
  n_step: 1
  bootstrap_truncated: false
  obs_dtype: float32
  device_storage: false
agent:
  sequence_length: 10
  gamma: 0.98999999999999999
  optimizer: adamw
  lr: 0.0001
  weight_decay: 0.01
  amsgrad: false
  adam_eps: 1e-08
  batch_size: 64
  grad_clip: 1
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 1
  target_update: 1000
  tau: 1
  double_dqn: false
  huber_delta: 1
  eps_start: 1
  eps_end: 0.01
  eps_decay_steps: 140000
