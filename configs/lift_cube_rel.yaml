# lift_cube_rel: configs/lift_cube.yaml on the task variant that also observes the target minus the
# cube position, with the entropy coefficient falling past 0 to -0.01 (an entropy penalty) over the
# same decay, 5M to 10M env steps, and Isaac Lab's reward curriculum (action_rate and joint_vel
# penalties from -1e-4 to -0.1) from 5M env steps. docs/results.md has the runs behind each change:
# - lift_cube's slow seeds grasp and lift by 4-14M env steps, then spend most of the rest learning
#   to carry the cube towards the target instead of to one place that suits all targets; with the
#   offset observed, seed 2's rolling training success was 0.505 at 9.8M (lift_cube: 0.01);
# - PPO trains the sampled policy, and at the action std that lift's exploration leaves (0.33-0.38)
#   the mean policy, the one evaluated and refined, lags far behind it (seed 2: 0.11 mean-action
#   success against 0.81 sampled at 12.3M). The penalty shrinks the std to about 0.12 by 12M;
# - under the -1e-4 penalties the mean policy chatters (action changes of about 0.9 per joint and
#   step while it holds the cube at the target) and drifts off the target by the final step, where
#   success is tested. With the curriculum from 5M seed 2 handed off at 50% mean-action success
#   after 10.44M env steps and 19.1 minutes on 2 threads (14.75M env steps without), seed 4 after
#   12.29M and 24.5 minutes (17.82M without).
# Those figures predate session 16, when the gripper was rate limited to 0.2 m/s and only seeds 2
# and 4 of 0-4 found the grasp. Without the limit (the servo closes the fingers in two steps, as
# Isaac Lab's finger PD does) all five found it by 2-4M env steps; alone on 2 threads seeds 2, 1,
# 4 and 0 handed off at 50% after 15.8, 16.6, 19.1 and 26.4 minutes (8.60M, 9.83M, 9.83M and
# 13.52M env steps); seed 3's mean policy chatters and was at 15% at the cap (docs/results.md,
# session 17).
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
