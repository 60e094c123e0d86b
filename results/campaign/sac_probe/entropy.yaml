# SAC probe (results/campaign/PLAN.md, session of 2026-12-23 third): the packaged SAC entry for the tower
# (configs/hyperparams/sac.yaml) with a lower entropy target (-4 for the 2 action dimensions, SB3's
# default -2): less exploration noise against the offset's 0.1 m range. --hyperparams results/campaign/sac_probe/entropy.yaml.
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
  target_entropy: -4.0
  policy_kwargs: "dict(net_arch=[128, 128])"
