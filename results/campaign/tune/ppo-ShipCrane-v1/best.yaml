# crane-rl tune, study ppo-ShipCrane-v1: the best of its trials, trial 13, value 1.16682
# (the best IQM v1 score over a trial's validations after the start) on ship_v1_val (64 episodes),
# as an rl-zoo3 entry for configs/hyperparams/ppo.yaml. Trials trained 2000000 env steps (n_envs 64, vec_env batched, seed 0);
# n_timesteps is the packaged entry's.
crane_rl/ShipCrane-v1:
  n_timesteps: 5000000.0
  policy: MlpPolicy
  n_envs: 64
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  normalize_kwargs:
    clip_reward: 100000.0
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.9864460280588316
  learning_rate: 0.00015754833947541732
  ent_coef: 0.00029244196309671745
  clip_range: 0.23926039725163556
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[256, 256], log_std_init=-0.899237118300575)
