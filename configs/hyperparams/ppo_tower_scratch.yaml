# The campaign's recipe for PPO from scratch on the tower (results/campaign/PLAN.md: entry 5,
# configs/sweeps/campaign_tower_scratch_ppo.yaml), as an rl-zoo3 entry: the packaged TowerCrane
# entry (ppo.yaml) with that sweep's params. It is the base of the tower PPO Optuna study (crane-rl tune
# --hyperparams; the keys the study does not sample keep these values); run it with the sweep's env
# kwargs (--env-kwargs '{"action_mode": "target_offset"}') and 64 batched envs. tests/test_sweep.py
# pins it to the sweep config.
crane_rl/TowerCrane-v1:
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  n_envs: 64
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
