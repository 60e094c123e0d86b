# crane-rl tune, study sac-TowerCrane-v1: the best of its trials, trial 2, value 0.744805
# (the best IQM v1 score over a trial's validations after the start) on tower_v1_val (64 episodes),
# as an rl-zoo3 entry for configs/hyperparams/sac.yaml. Trials trained 100000 env steps (n_envs 1, vec_env dummy, seed 0);
# n_timesteps is the packaged entry's.
crane_rl/TowerCrane-v1:
  n_timesteps: 10000.0
  policy: MlpPolicy
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 10000
  learning_starts: 0
  batch_size: 256
  learning_rate: 0.0005705385668376791
  train_freq: 16
  gradient_steps: 4
  gamma: 0.99
  tau: 0.001
  ent_coef: auto
  policy_kwargs: dict(net_arch=[128, 128])
