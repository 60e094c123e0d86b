# crane-rl tune, study ppo-ShipCrane-v1: the best of its trials, trial 1, IQM v1 score 0.752286 on ship_v1_val (64 episodes),
# as an rl-zoo3 entry for configs/hyperparams/ppo.yaml. Trials trained 2000000 env steps (n_envs 64, vec_env batched, seed 0);
# n_timesteps is the packaged entry's.
crane_rl/ShipCrane-v1:
  n_timesteps: 5000000.0
  policy: MlpPolicy
  n_envs: 64
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  normalize_kwargs:
    clip_reward: 100000.0
  n_steps: 256
  batch_size: 128
  n_epochs: 7
  gamma: 0.99
  gae_lambda: 0.9627868076334538
  learning_rate: 1.7240460099242286e-05
  ent_coef: 0.00010013831806758099
  clip_range: 0.11204509432585397
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-0.9880863911455218)
