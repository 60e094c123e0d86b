# Campaign entry 5 (issue 15, results/campaign/PLAN.md): PPO from scratch on both cranes, 3 seeds x 5e6
# env steps, action_mode target_offset (the policy sets the suspension point's offset from the
# operator's target: 0.75 after 1e5 tower steps where the rate mode ended at 0.00, learnability.md),
# so PyBullet envs (8 in-process), selected by the IQM v1 val score, checkpointed every 1e5 steps.
#   nice -n 15 crane-rl sweep configs/sweeps/campaign_scratch_ppo.yaml --workers 1
name: campaign_scratch_ppo
out: runs/campaign/scratch_ppo
algos: [ppo]
envs: [crane_rl/TowerCrane-v1, crane_rl/ShipCrane-v1]
seeds: [0, 1, 2]
residual: [false]
timesteps: 5000000
train_args:
  n_envs: 8
  vec_env: dummy
  env_kwargs: {action_mode: target_offset}
  selection: v1-score
  eval_freq: 250000
  checkpoint_freq: 100000
  params:
    n_steps: 256
    batch_size: 256
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
eval:
  suites: [tower_v1_val, ship_v1_val]
  episodes: null
