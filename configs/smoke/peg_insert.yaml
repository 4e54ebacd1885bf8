# tiny peg_insert study for CI (scripts/sweep --smoke): Table 1 ES settings, PPO hands over at half
# the budget, ES runs 2 generations of 2 pairs (peg physics runs at 480 Hz). Not a learning check.
task: peg_insert
seed: 0
threads: 2
env:
  num_envs: 4
budget:
  total_env_steps: 2400
  handoff: {enabled: true, success_rate: 0.5, window: 20, max_fraction: 0.5}
ppo:
  steps_per_env: 24
  learning_rate: 1.0e-3
  epochs: 1
  minibatches: 2
  actor:  {hidden: [32, 32], activation: elu}
  critic: {hidden: [32, 32], activation: elu}
  checkpoint_every: 5
es: {sigma: 0.03, learning_rate: 3.0e-4, pairs: 2, eval_every: 2}
eval:
  episodes: 4
