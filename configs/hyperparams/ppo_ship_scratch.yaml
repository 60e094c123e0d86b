# The campaign's recipe for PPO from scratch on the ship (results/campaign/PLAN.md: entry 14,
# configs/sweeps/campaign_ship_scratch_ppo_gl099_ent.yaml), as an rl-zoo3 entry: the packaged ShipCrane
# entry (ppo.yaml) with that sweep's params. It is the base of the ship PPO Optuna study (crane-rl tune
# --hyperparams; the keys the study does not sample keep these values); run it with the sweep's env
# kwargs (--env-kwargs '{"action_mode": "target_offset", "reward": {"sway_shape": "log",
# "sway_ref_deg": 1.0}}') and 64 batched envs. tests/test_sweep.py pins it to the sweep config.
crane_rl/ShipCrane-v1:
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  n_envs: 64
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  normalize_kwargs: {clip_reward: 100000.0}
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  gamma: 0.998
  gae_lambda: 0.99
  learning_rate: !!float 3e-4
  ent_coef: 0.01
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
