# reach: the fast sanity task (not in the paper), sized for 2 CPU cores. PPO settings
# (docs/experiments/reach-ppo-tuning.md): 64 envs, initial std 0.25 and gamma 0.95 / lambda 0.9
# learned fastest of the variants tried; 3M env steps reach >= 90% success with mean actions.
# Handoff at 50% rolling training success; ES then gets the rest of the budget (Lift-Cube's
# Table 1 ES settings).
task: reach
seed: 0
threads: 0
env:
  num_envs: 64
budget:
  total_env_steps: 3000000
  handoff:
    enabled: true
    success_rate: 0.5
    window: 200
    plateau_iterations: 0
    max_fraction: 0.83
ppo:
  steps_per_env: 24
  learning_rate: 1.0e-3
  schedule: adaptive
  desired_kl: 0.01
  gamma: 0.95
  lam: 0.9
  clip: 0.2
  value_clip: true
  entropy_coef: 0.0
  value_coef: 1.0
  epochs: 5
  minibatches: 4
  max_grad_norm: 1.0
  init_std: 0.25
  normalize_observations: true
  actor:  {hidden: [64, 64], activation: elu}
  critic: {hidden: [64, 64], activation: elu}
  checkpoint_every: 50
  eval_every: 100
  select: best_validation   # the rule every arm applies (docs/experiments/refinement-selection.md)
es:
  method: tdes
  sigma: 0.0125
  sigma_decay: 0.99
  sigma_min: 1.0e-3
  # Lift-Cube's Table 1 value 0.005 x sigma 0.0125 (docs/es.md); open_drawer's 4x rate and
  # undiscounted fitness left reach at its handoff policy (docs/experiments/refinement-confirmation.md)
  learning_rate: 6.25e-5
  # x sigma_t / sigma: at a constant rate the rank-scored step grows as 1 / sigma_t (3.7x by
  # reach's generation 130) and the centers drift below the handoff policy; following sigma they
  # hold (docs/experiments/refinement-reach-schedule.md)
  learning_rate_schedule: sigma
  optimizer: sgd
  pairs: 32
  episodes_per_candidate: 1
  action_std: 0.01
  gamma: 0.99               # ES fitness discount: PPO's 0.95 would hide the final steps
  select: best_validation   # never below the parent on validation (docs/experiments/refinement-selection.md)
  eval_every: 5
eval:
  episodes: 100
  seed: 1000000
