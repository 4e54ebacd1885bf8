# lift_cube: the rsl_rl LiftCubePPORunnerCfg (clip, 5 epochs x 4 minibatches, adaptive KL, gamma
# 0.98) sized for a 2-core CPU (docs/results.md has the runs behind each change):
# - 128 envs instead of 4096 (on reach, smaller batches with more updates learned faster per step);
# - 96 steps per env and lr 5e-4 (Table 1 and Isaac Lab: 24 and 1e-4; the 96 and 5e-4 are
#   open_drawer's): 3x the mean-action return at 8M env steps, the 12,288-sample batch being 4x the
#   24-step one;
# - [128, 64] networks instead of [256, 128, 64]: 2.3x the env steps per second on one thread, as
#   good per env step in the runs made;
# - init_std 0.5 and an entropy bonus of 0.003 for 5M env steps, falling linearly to 0 by 10M
#   (Isaac Lab: 1.0 and 0.006, constant), desired_kl 0.02 (0.01). The lifting reward needs a grasp:
#   with no bonus (or 0.001, or 0.003 decaying from the start) the std fell below 0.19 by 4M steps
#   and PPO never closed the gripper (runs N, R, S); with 0.003 held, the policy grasped by 4.3M
#   steps (run Q) but its std rose to 0.74 and it could not hold the cube at the target (Q2); with
#   the decay, run T handed off at 50% rolling success after 11.4M steps and, trained on, passed
#   50% mean-action success at 15.97M (0.89 at 17.8M; docs/results.md).
# Budget and handoff: the paper's 83:17 split, or 50% mean-action success at the periodic
# evaluation. Rolling training success (off here) fired at 11.4M on seed 0 (run T) while the mean
# policy, the one the refiner perturbs, succeeded in 1.5% of episodes; its periodic evaluation
# passed 50% at 15.97M. 24M env steps cap PPO at 19.9M.
# Evaluations (200 mean-action episodes, outside the budget) every 50 PPO iterations and every 20
# ES generations: at every 5 generations they cost 60% on top of the candidates' own env steps.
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
es:
  method: tdes
  sigma: 0.0125
  sigma_decay: 0.99
  sigma_min: 1.0e-3
  learning_rate: 6.25e-5   # Table 1: 0.005 x sigma 0.0125 (docs/es.md: the paper's g carries sigma)
  # x sigma_t / 0.0125: the paper's step, constant while sigma decays. At a constant rate the step
  # grows 12.5x by the sigma floor: on seed 1, Gaussian ES and TD-ES took the handoff policy's
  # 0.75 mean-action success to 0.00 (docs/es.md, docs/results.md)
  learning_rate_schedule: sigma
  optimizer: sgd
  pairs: 32
  episodes_per_candidate: 1
  action_std: 0.01
  gamma: 0.99
  eval_every: 20
eval:
  episodes: 100
  seed: 1000000
