# crane-rl tune, study sac-TowerCrane-v1-tail: the best of its trials, trial 0, value 0.56572
# (the mean IQM v1 score of a trial's validations from 50000 env steps on) on tower_v1_val (64 episodes),
# as an rl-zoo3 entry for configs/hyperparams/sac.yaml. Trials trained 100000 env steps (n_envs 1, vec_env dummy, seed 0);
# n_timesteps is the packaged entry's.
crane_rl/TowerCrane-v1:
  n_timesteps: 10000.0
  policy: MlpPolicy
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  learning_rate: 0.0003
  train_freq: 4
  gradient_steps: 2
  gamma: 0.99
  tau: 0.005
  ent_coef: auto
  policy_kwargs: dict(net_arch=[128, 128])
