# tiny open_drawer run for CI: two iterations, well under a minute
task: open_drawer
seed: 0
threads: 2
env:
  num_envs: 4
budget:
  total_env_steps: 768
  handoff: {enabled: false}
ppo:
  steps_per_env: 96
  epochs: 1
  minibatches: 2
  actor:  {hidden: [32, 32], activation: elu}
  critic: {hidden: [32, 32], activation: elu}
  checkpoint_every: 1
eval:
  episodes: 4
