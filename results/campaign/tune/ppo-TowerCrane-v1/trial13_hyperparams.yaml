crane_rl/TowerCrane-v1:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 64
  normalize: '{''norm_obs'': True, ''norm_reward'': True}'
  n_steps: 128
  batch_size: 64
  n_epochs: 8
  gamma: 0.995
  gae_lambda: 0.9718380755485792
  learning_rate: 2.7361221400237456e-05
  ent_coef: 0.0009963548717832086
  clip_range: 0.19325009894412484
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-0.8817696125454737)
