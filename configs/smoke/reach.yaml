# tiny reach run for CI: a few iterations, well under a minute
task: reach
seed: 0
threads: 2
env:
  num_envs: 8
budget:
  total_env_steps: 1920
  handoff:
    enabled: true
    success_rate: 0.9
    window: 20
    max_fraction: 1.0
ppo:
  steps_per_env: 24
  learning_rate: 1.0e-3
  init_std: 0.5
  epochs: 2
  minibatches: 2
  actor:  {hidden: [32, 32], activation: elu}
  critic: {hidden: [32, 32], activation: elu}
  checkpoint_every: 5
eval:
  episodes: 8
