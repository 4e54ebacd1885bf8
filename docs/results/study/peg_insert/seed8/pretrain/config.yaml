task: peg_insert
seed: 8
threads: 1
tensorboard: true
env:
  num_envs: 128
  curriculum_env_steps: 0
budget:
  total_env_steps: 2000000
  refine_env_steps: 500000
  handoff:
    enabled: true
    success_rate: 0
    eval_success_rate: 0.5
    window: 200
    plateau_iterations: 0
    plateau_env_steps: 147456
    plateau_margin_se: 2
    plateau_min_success: 0.4
    max_fraction: 1
ppo:
  steps_per_env: 24
  learning_rate: 0.001
  schedule: adaptive
  desired_kl: 0.008
  gamma: 0.99
  lam: 0.95
  clip: 0.2
  value_clip: true
  entropy_coef: 0
  entropy_decay_start: 0
  entropy_decay_steps: 0
  entropy_coef_final: 0
  value_coef: 1
  epochs: 5
  minibatches: 4
  max_grad_norm: 1
  init_std: 1
  noise_correlation: []
  normalize_observations: true
  obs_clip: 10
  actor: {hidden: [256, 128, 64], activation: elu}
  critic: {hidden: [256, 128, 64], activation: elu}
  checkpoint_every: 50
  eval_every: 16
  select: best_validation
es:
  method: tdes
  beta: 2
  truncated_std: 0.5
  sigma: 0.03
  sigma_decay: 0.99
  sigma_min: 0.001
  learning_rate: 3e-04
  learning_rate_schedule: sigma
  optimizer: sgd
  weight_decay: 0
  pairs: 32
  episodes_per_candidate: 1
  action_std: 0.01
  gamma: 0.99
  fitness: return
  select: best_validation
  eval_every: 5
  checkpoint_every: 10
eval:
  episodes: 100
  seed: 1000000
