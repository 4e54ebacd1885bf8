# tiny reach study for CI (scripts/sweep --smoke): PPO hands over at half the budget, every ES arm
# refines for about 3 generations; each run takes seconds. Not a learning check.
task: reach
seed: 0
threads: 2
env:
  num_envs: 8
budget:
  total_env_steps: 12000
  handoff: {enabled: true, success_rate: 0.9, window: 20, max_fraction: 0.5}
ppo:
  steps_per_env: 24
  learning_rate: 1.0e-3
  init_std: 0.5
  epochs: 2
  minibatches: 2
  actor:  {hidden: [32, 32], activation: elu}
  critic: {hidden: [32, 32], activation: elu}
  checkpoint_every: 5
es: {sigma: 0.0125, learning_rate: 6.25e-5, pairs: 4, eval_every: 2}
eval:
  episodes: 8
