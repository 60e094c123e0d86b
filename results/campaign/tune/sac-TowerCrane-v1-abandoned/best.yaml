# crane-rl tune, study sac-TowerCrane-v1: the best of its trials, trial 1, IQM v1 score 0.0986264 on tower_v1_val (64 episodes),
# as an rl-zoo3 entry for configs/hyperparams/sac.yaml. Trials trained 100000 env steps (n_envs 1, vec_env dummy, seed 0);
# n_timesteps is the packaged entry's.
crane_rl/TowerCrane-v1:
  n_timesteps: 10000.0
  policy: MlpPolicy
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 128
  learning_rate: 6.75031252159592e-05
  train_freq: 8
  gradient_steps: 1
  gamma: 0.98
  tau: 0.01
  ent_coef: auto
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-3.1934524105750186)
