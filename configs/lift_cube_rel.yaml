# lift_cube_rel: configs/lift_cube.yaml on the task variant that also observes the target minus the
# cube position (docs/tasks.md), with two additions for the mean policy, the one evaluated and
# refined (docs/experiments/lift-target-offset.md, reward-curriculum.md):
# - the entropy coefficient falls past 0 to -0.01 (an entropy penalty) over the same decay, 5M to
#   10M env steps: at the action std that lift's exploration leaves (0.33-0.38) the mean policy
#   lags far behind the sampled one, and the penalty shrinks the std to about 0.1;
# - Isaac Lab's reward curriculum (action_rate and joint_vel penalties from -1e-4 to -0.1) from 5M
#   env steps: under the -1e-4 penalties the mean policy chatters and drifts off the target by the
#   final step, where success is tested.
# Alone on 2 threads, seeds 0, 1, 2 and 4 hand off at 50% mean-action success after 13.52M, 9.83M,
# 8.60M and 9.83M env steps (26.4, 16.6, 15.8 and 19.1 minutes); seed 3's mean policy chatters and
# stops at the PPO cap at 15% (docs/results.md, lift_cube_rel).
task: lift_cube_rel
seed: 0
threads: 0
env:
  num_envs: 128
  curriculum_env_steps: 5000000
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
  entropy_coef_final: -0.01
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
  # grows 12.5x by the sigma floor, and Gaussian ES and TD-ES take a 0.75 handoff policy to 0.00
  # (docs/es.md, docs/experiments/es-learning-rate.md)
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
