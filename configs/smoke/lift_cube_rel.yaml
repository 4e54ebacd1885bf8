# tiny lift_cube_rel study for CI: configs/smoke/lift_cube.yaml on the task variant that observes
# the target minus the cube position. Each run takes seconds. Not a learning check.
task: lift_cube_rel
seed: 0
threads: 2
env:
  num_envs: 4
budget:
  total_env_steps: 6000
  handoff: {enabled: true, success_rate: 0.5, window: 20, max_fraction: 0.5}
ppo:
  steps_per_env: 24
  learning_rate: 1.0e-4
  epochs: 1
  minibatches: 2
  actor:  {hidden: [32, 32], activation: elu}
  critic: {hidden: [32, 32], activation: elu}
  checkpoint_every: 5
es: {sigma: 0.0125, learning_rate: 6.25e-5, pairs: 2, eval_every: 2}
eval:
  episodes: 4
