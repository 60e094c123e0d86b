# Ship SAC probe (issue 15): the packaged ShipCrane-v1 SAC entry with gamma 0.995 (with K = 8 held
# steps a decision is 0.4 s, so gamma 0.995 looks about 80 s ahead; 0.99 about 40 s).
crane_rl/ShipCrane-v1:
  n_timesteps: 50000
  policy: MlpPolicy
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  learning_rate: !!float 3e-4
  train_freq: 4
  gradient_steps: 2
  gamma: 0.995
  tau: 0.005
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[128, 128])"
