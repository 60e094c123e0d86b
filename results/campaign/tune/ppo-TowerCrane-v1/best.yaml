# crane-rl tune, study ppo-TowerCrane-v1: the best of its trials, trial 15, value 1.03116
# (the mean IQM v1 score of a trial's validations from 500000 env steps on) on tower_v1_val (64 episodes),
# as an rl-zoo3 entry for configs/hyperparams/ppo.yaml. Trials trained 1000000 env steps (n_envs 64, vec_env batched, seed 0);
# n_timesteps is the packaged entry's.
crane_rl/TowerCrane-v1:
  n_timesteps: 5000000.0
  policy: MlpPolicy
  n_envs: 64
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 128
  batch_size: 128
  n_epochs: 7
  gamma: 0.99
  gae_lambda: 0.9423466075652588
  learning_rate: 3.499863987110777e-05
  ent_coef: 0.00015861171162859022
  clip_range: 0.2298020164543653
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-0.7744058047080183)
