# SAC probe (results/campaign/PLAN.md, session of 2026-12-23 third): the packaged SAC entry for the tower
# (configs/hyperparams/sac.yaml) with state-dependent exploration (gSDE) and log_std_init -3, as
# rl-zoo3's PyBullet SAC entries. Trained with --hyperparams results/campaign/sac_probe/sde.yaml.
crane_rl/TowerCrane-v1:
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  learning_rate: !!float 3e-4
  train_freq: 4
  gradient_steps: 2
  gamma: 0.99
  tau: 0.005
  ent_coef: 'auto'
  use_sde: True
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-3)"
