task: lift_cube_rel
seed: 8
threads: 1
tensorboard: true
env:
  num_envs: 128
  curriculum_env_steps: 5000000
budget:
  total_env_steps: 24000000
  refine_env_steps: 2300000
  handoff:
    enabled: true
    success_rate: 0
    eval_success_rate: 0.5
    window: 200
    plateau_iterations: 0
    plateau_env_steps: 1843200
    plateau_margin_se: 2
    plateau_min_success: 0.4
    max_fraction: 1
ppo:
  steps_per_env: 96
  learning_rate: 5e-04
  schedule: adaptive
  desired_kl: 0.02
  gamma: 0.98
  lam: 0.95
  clip: 0.2
  value_clip: true
  entropy_coef: 0.003
  entropy_decay_start: 5000000
  entropy_decay_steps: 5000000
  entropy_coef_final: -0.01
  value_coef: 1
  epochs: 5
  minibatches: 4
  max_grad_norm: 1
  init_std: 0.5
  noise_correlation: []
  normalize_observations: true
  obs_clip: 10
  actor: {hidden: [128, 64], activation: elu}
  critic: {hidden: [128, 64], activation: elu}
  checkpoint_every: 50
  eval_every: 50
  select: best_validation
es:
  method: tdes
  beta: 2
  truncated_std: 0.5
  sigma: 0.0125
  sigma_decay: 0.99
  sigma_min: 0.001
  learning_rate: 6.25e-05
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
