# tiny open_drawer study for CI (scripts/sweep --smoke): Table 1 settings (96 steps per update),
# PPO hands over at half the budget, ES runs 2 generations of 2 pairs. Not a learning check.
task: open_drawer
seed: 0
threads: 2
env:
  num_envs: 4
budget:
  total_env_steps: 8000
  handoff: {enabled: true, success_rate: 0.5, window: 20, max_fraction: 0.5}
ppo:
  steps_per_env: 96
  learning_rate: 5.0e-4
  epochs: 1
  minibatches: 2
  actor:  {hidden: [32, 32], activation: elu}
  critic: {hidden: [32, 32], activation: elu}
  checkpoint_every: 5
es: {sigma: 0.025, learning_rate: 2.5e-4, pairs: 2, eval_every: 2}
eval:
  episodes: 4
