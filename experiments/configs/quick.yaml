# The default experiment of scripts/quickstart.sh: a small version of Table 2 (highway-fast-v0) that
# finishes in a few minutes on 2 cores and produces a real table and plot. Not a paper result: too few
# steps and seeds. For the paper's table run table2_highway.yaml.
sweep:
  name: quick
  base: highway.yaml
  models: [mamba, dqn]
  clips: [0.5]
  seeds: [0, 1, 2]
  variants: [full]
  baselines: [random]
  set: [run.total_steps=3000, run.eval_every=0, run.checkpoint_every=1000, agent.eps_decay_steps=2100]
  reference: {model: mamba, clip: 0.5}
