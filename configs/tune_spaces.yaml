# Optuna search spaces of `crane-rl tune` (crane_rl/evaluation/tune/), one section per
# algorithm. A key is an SB3 hyperparameter of the algorithm (as in configs/hyperparams/<algo>.yaml)
# or one of
#   net_arch        the hidden layers (policy_kwargs' net_arch); choices: label -> layers
#   log_std_init    the Gaussian policy's initial log standard deviation (policy_kwargs); SAC reads it
#                   only with use_sde (its actor computes the log std otherwise), so a SAC space without
#                   use_sde may not sample it
#   residual_scale  TrainConfig.residual_scale: sampled in residual studies without --residual-scale
#   action_repeat   TrainConfig.action_repeat (env steps per decision): sampled without --action-repeat
# and its value the distribution:
#   {type: float, low: L, high: H}        optional log: true, step: S (not with log)
#   {type: int, low: L, high: H}          optional log: true, step: S
#   {type: categorical, choices: [a, b]}  or choices: {label: value, ...} (the trial records the label)
# A hyperparameter that is not sampled keeps the base entry's value (the packaged one, or --hyperparams').
# A fresh study's first trial is the base entry itself where the space can give all its values (so a
# study shows whether tuning beat the recipe it started from). PPO's batch_size is fitted
# to the rollout: the largest divisor of n_steps * n_envs not above the sampled value (no truncated
# mini-batch); each trial records the entry it trained with. Changing a section changes the study:
# a study created with other spaces is refused (choose another --study-name).

ppo:
  learning_rate: {type: float, low: 1.0e-5, high: 1.0e-3, log: true}
  n_steps: {type: categorical, choices: [64, 128, 256, 512, 1024]}
  batch_size: {type: categorical, choices: [64, 128, 256, 512, 1024, 2048, 4096]}
  n_epochs: {type: int, low: 1, high: 10}
  gamma: {type: categorical, choices: [0.99, 0.995, 0.998, 0.999]}
  gae_lambda: {type: float, low: 0.9, high: 0.99}
  clip_range: {type: float, low: 0.1, high: 0.3}
  ent_coef: {type: float, low: 1.0e-8, high: 1.0e-2, log: true}
  log_std_init: {type: float, low: -3.0, high: 0.0}
  net_arch: {type: categorical, choices: {small: [64, 64], medium: [256, 256]}}
  residual_scale: {type: float, low: 0.1, high: 1.0}

# SAC's trials are bound by their gradient steps, not by the env (one PyBullet env step is about 0.2 ms, a
# gradient step of a [128, 128] SAC about 10 ms on one loaded core: results/campaign/PLAN.md, session of
# 2026-12-22 (fifth)), so a trial costs about its replay ratio, gradient_steps / train_freq, times its env
# steps. The choices bound that ratio to [1/16, 1] and the networks to at most [256, 256]: rl-zoo3's wider
# space (train_freq 1 with 16 gradient steps, [400, 300]) makes single trials 16x and more the cost of the
# packaged entry's (ratio 1/2), hours each on 2 cores. Holding each decision for K env steps lifted the
# packaged entry from about 0.69 (K = 1) to about 1.0 (K = 8) on the tower's val suite and cuts the gradient
# steps per env step K-fold (results/campaign/sac_probe/action_repeat/): K = 1 is left out of the space (its
# measured 14-trial study: results/campaign/tune/sac-TowerCrane-v1-tail/), so a study's base entry (at K = 1)
# is not enqueued.
sac:
  learning_rate: {type: float, low: 1.0e-5, high: 1.0e-3, log: true}
  batch_size: {type: categorical, choices: [64, 128, 256, 512]}
  buffer_size: {type: categorical, choices: [10000, 100000, 1000000]}
  learning_starts: {type: categorical, choices: [0, 1000, 10000]}
  tau: {type: categorical, choices: [0.001, 0.005, 0.01, 0.02, 0.05]}
  gamma: {type: categorical, choices: [0.98, 0.99, 0.995, 0.999]}
  train_freq: {type: categorical, choices: [4, 8, 16]}
  gradient_steps: {type: categorical, choices: [1, 2, 4]}
  net_arch: {type: categorical, choices: {64x64: [64, 64], 128x128: [128, 128], 256x256: [256, 256]}}
  residual_scale: {type: float, low: 0.1, high: 1.0}
  action_repeat: {type: categorical, choices: [2, 4, 8, 16]}
