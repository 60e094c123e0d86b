# crane-rl tune, study sac-TowerCrane-v1-held: the best of its trials, trial 22, value 0.944161
# (the mean IQM v1 score of a trial's validations from 50000 env steps on) on tower_v1_val (64 episodes),
# as an rl-zoo3 entry for configs/hyperparams/sac.yaml. Trials trained 100000 env steps (n_envs 1, vec_env dummy, seed 0);
# n_timesteps is the packaged entry's.
# each decision held for 4 env steps: crane-rl train --action-repeat 4
crane_rl/TowerCrane-v1:
  n_timesteps: 10000.0
  policy: MlpPolicy
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 1000000
  learning_starts: 1000
  batch_size: 512
  learning_rate: 0.0009434851829754875
  train_freq: 8
  gradient_steps: 1
  gamma: 0.99
  tau: 0.02
  ent_coef: auto
  policy_kwargs: dict(net_arch=[256, 256])
