# lift_cube: the rsl_rl LiftCubePPORunnerCfg (clip, 5 epochs x 4 minibatches, adaptive KL, gamma
# 0.98) sized for a 2-core CPU (docs/experiments/lift-ppo-settings.md, lift-grasp-gate.md):
# - 128 envs instead of 4096, [128, 64] networks instead of [256, 128, 64] (1.9x the env steps per
#   second, as good per env step);
# - 96 steps per env and lr 5e-4 (open_drawer's Table 1 values; Lift-Cube's are 24 and 1e-4): the
#   12,288-sample batch triples the return at equal env steps;
# - init_std 0.5 and an entropy bonus of 0.003 held for 5M env steps, falling linearly to 0 by 10M
#   (Isaac Lab: 1.0 and 0.006, constant), desired_kl 0.02. The lifting reward pays only for a
#   grasped cube; without the bonus the std collapses before the gripper ever closes on it, and
#   with the bonus held throughout the policy stays too noisy to hold the cube at the target.
# Budget and handoff: the paper's 83:17 split of 24M env steps (PPO at most 19.92M), or 50%
# mean-action success at the periodic evaluation: rolling training success, with the exploration
# noise, passes 50% millions of env steps before the mean policy, the one ES refines, does.
# Evaluations (eval.episodes mean-action validation episodes, outside the budget) every 50 PPO
# iterations and every 5 ES generations (about 30% on top of the candidates' env steps): the
# handoff and the best-validation selection read them.
task: lift_cube
seed: 0
threads: 0
env:
  num_envs: 128
budget:
  total_env_steps: 24000000
  handoff:
    enabled: true
    success_rate: 0
    eval_success_rate: 0.5
    window: 200
    plateau_iterations: 0
    max_fraction: 0.83
ppo:
  steps_per_env: 96
  learning_rate: 5.0e-4
  schedule: adaptive
  desired_kl: 0.02
  gamma: 0.98
  lam: 0.95
  clip: 0.2
  value_clip: true
  entropy_coef: 0.003
  entropy_decay_start: 5000000
  entropy_decay_steps: 5000000
  value_coef: 1.0
  epochs: 5
  minibatches: 4
  max_grad_norm: 1.0
  init_std: 0.5
  normalize_observations: true
  actor:  {hidden: [128, 64], activation: elu}
  critic: {hidden: [128, 64], activation: elu}
  checkpoint_every: 50
  eval_every: 50
  select: best_validation   # the rule every arm applies (docs/experiments/refinement-selection.md)
es:
  method: tdes
  sigma: 0.0125
  sigma_decay: 0.99
  sigma_min: 1.0e-3
  learning_rate: 6.25e-5   # Table 1: 0.005 x sigma 0.0125 (docs/es.md: the paper's g carries sigma)
  # x sigma_t / 0.0125: the paper's step, constant while sigma decays. At a constant rate the step
  # grows 12.5x by the sigma floor, and Gaussian ES and TD-ES take a 0.75 handoff policy to 0.00
  # (docs/es.md, docs/experiments/es-learning-rate.md)
  learning_rate_schedule: sigma
  optimizer: sgd
  pairs: 32
  episodes_per_candidate: 1
  action_std: 0.01
  gamma: 0.99
  # every step weighs the same, and the refined policy is the best center on validation: the two
  # changes that held on open_drawer and reach (docs/experiments/refinement-confirmation.md)
  fitness: return
  select: best_validation
  eval_every: 5
eval:
  episodes: 100
  seed: 1000000
