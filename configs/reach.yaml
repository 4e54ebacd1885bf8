# reach: the fast sanity task (not in the paper). PPO-only by default; sized for 2 CPU cores.
task: reach
seed: 0
threads: 0
env:
  num_envs: 64
budget:
  total_env_steps: 3000000
  handoff:
    enabled: false
    success_rate: 0.9
    window: 200
    plateau_iterations: 0
    max_fraction: 0.83
ppo:
  steps_per_env: 24
  learning_rate: 1.0e-3
  schedule: adaptive
  desired_kl: 0.01
  gamma: 0.99
  lam: 0.95
  clip: 0.2
  value_clip: true
  entropy_coef: 0.0
  value_coef: 1.0
  epochs: 5
  minibatches: 4
  max_grad_norm: 1.0
  init_std: 0.5
  normalize_observations: true
  actor:  {hidden: [64, 64], activation: elu}
  critic: {hidden: [64, 64], activation: elu}
  checkpoint_every: 50
eval:
  episodes: 200
  seed: 1000000
