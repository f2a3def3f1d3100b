run:
  name: CartPole-v1__transformer__full__clip10__seed1
  out_dir: /tmp/cpm2/cartpole_masked/runs
  total_steps: 30000
  seed: 1
  device: cpu
  cuda_graph: false
  threads: 1
  eval_every: 0
  eval_episodes: 10
  checkpoint_every: 10000
  tensorboard: true
  smoothing: 0.90000000000000002
  summary_from_step: 0
  summary_to_step: 0
  baseline_policy: ""
  variant: full
env:
  id: CartPole-v1
  options:
    masked_velocity: true
model:
  encoder: transformer
  d_model: 64
  head_hidden: [64]
  dueling: false
  embedding:
    kind: mlp
    hidden: [64]
  mamba:
    d_state: 16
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
  gru:
    hidden: 0
    num_layers: 1
  transformer:
    n_layers: 2
    n_heads: 8
    ffn_mult: 4
    dropout: 0
    pre_ln: false
replay:
  capacity: 50000
  sampler: prioritized
  storage: sequence
  padding: repeat
  alpha: 0.59999999999999998
  beta0: 0.40000000000000002
  priority_eps: 9.9999999999999995e-07
  clip_priority_td: false
  weight_norm: batch_max
  n_step: 1
  bootstrap_truncated: true
  obs_dtype: float32
  device_storage: false
agent:
  sequence_length: 8
  gamma: 0.98999999999999999
  optimizer: adam
  lr: 0.00025000000000000001
  weight_decay: 0.01
  amsgrad: false
  adam_eps: 1e-08
  batch_size: 64
  grad_clip: 10
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 1
  target_update: 500
  tau: 1
  double_dqn: true
  huber_delta: 1
  eps_start: 1
  eps_end: 0.050000000000000003
  eps_decay_steps: 9000
