sweep:
  name: table2_highway
  base: /work/main/experiments/configs/highway.yaml
  out_dir: /tmp/table2-runs
  models: [mamba, lstm, transformer, dqn]
  variants: [full]
  clips: [1, 0.5, 0.10000000000000001]
  seeds: [0, 1, 2, 3, 4]
  set: [run.device=cuda, run.cuda_graph=true, run.threads=3]
  baselines: [random, constant]
  reference:
    model: mamba
    clip: 0.5
    variant: full
