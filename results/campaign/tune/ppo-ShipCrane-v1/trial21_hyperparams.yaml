crane_rl/ShipCrane-v1:
  n_timesteps: 2000000
  policy: MlpPolicy
  n_envs: 64
  normalize: '{''norm_obs'': True, ''norm_reward'': True}'
  normalize_kwargs:
    clip_reward: 100000.0
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.985903330755963
  learning_rate: 6.241459637543858e-05
  ent_coef: 0.0002307682362038183
  clip_range: 0.1986541028309854
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[256, 256], log_std_init=-0.9658457226312878)
