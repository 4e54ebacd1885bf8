# lift_cube: paper Table 1 PPO settings (lr 1e-4, 24 steps per env per update) and the rsl_rl
# LiftCubePPORunnerCfg (networks, clip, entropy 0.006, 5 epochs x 4 minibatches, adaptive KL
# 0.01); sized for a 2-core CPU (128 envs instead of 4096: on reach, smaller batches with more
# updates learned faster per env step). gamma 0.99 as the paper states (Isaac Lab's lift agent
# uses 0.98). Handoff: the paper's 83:17 split, or 50% rolling success.
task: lift_cube
seed: 0
threads: 0
env:
  num_envs: 128
budget:
  total_env_steps: 20000000
  handoff:
    enabled: true
    success_rate: 0.5
    window: 200
    plateau_iterations: 0
    max_fraction: 0.83
ppo:
  steps_per_env: 24
  learning_rate: 1.0e-4
  schedule: adaptive
  desired_kl: 0.01
  gamma: 0.99
  lam: 0.95
  clip: 0.2
  value_clip: true
  entropy_coef: 0.006
  value_coef: 1.0
  epochs: 5
  minibatches: 4
  max_grad_norm: 1.0
  init_std: 1.0
  normalize_observations: true
  actor:  {hidden: [256, 128, 64], activation: elu}
  critic: {hidden: [256, 128, 64], activation: elu}
  checkpoint_every: 50
  eval_every: 100
es:
  method: tdes
  sigma: 0.0125
  sigma_decay: 0.99
  sigma_min: 1.0e-3
  learning_rate: 6.25e-5   # Table 1: 0.005 x sigma 0.0125 (docs/es.md: the paper's g carries sigma)
  optimizer: sgd
  pairs: 32
  episodes_per_candidate: 1
  action_std: 0.01
  gamma: 0.99
  eval_every: 5
eval:
  episodes: 100
  seed: 1000000
