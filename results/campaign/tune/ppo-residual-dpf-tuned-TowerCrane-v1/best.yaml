# crane-rl tune, study ppo-residual-dpf-tuned-TowerCrane-v1: the best of its trials, trial 24, IQM v1 score 1.08186 on tower_v1_val (64 episodes),
# as an rl-zoo3 entry for configs/hyperparams/ppo.yaml. Trials trained 300000 env steps (n_envs 64, vec_env batched, seed 0);
# n_timesteps is the packaged entry's.
# residual on dpf-tuned: crane-rl train --residual --residual-base dpf-tuned --residual-scale 0.7498580608152056
crane_rl/TowerCrane-v1:
  n_timesteps: 120000.0
  policy: MlpPolicy
  n_envs: 64
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 1024
  n_epochs: 1
  gamma: 0.995
  gae_lambda: 0.9001306378263387
  learning_rate: 0.00041375178858449546
  ent_coef: 2.4077518761130654e-05
  clip_range: 0.16485512415778336
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[256, 256], log_std_init=-1.5390333811453838)
