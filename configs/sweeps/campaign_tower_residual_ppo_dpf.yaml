# Campaign entry 2 (issue 15, results/campaign/PLAN.md): residual PPO on the (filtered, v1) thesis DPF,
# TowerCrane-v1, otherwise as campaign_tower_residual_ppo.yaml.
#   nice -n 15 crane-rl sweep configs/sweeps/campaign_tower_residual_ppo_dpf.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# 64 batched envs x 256 steps per update, batch 1024, 5 epochs: results/campaign/recipe_checks.md.
name: campaign_tower_residual_ppo_dpf
out: runs/campaign/tower_residual_ppo_dpf
algos: [ppo]
envs: [crane_rl/TowerCrane-v1]
seeds: [0, 1, 2, 3, 4]
residual: [true]
timesteps: 5000000
train_args:
  residual_base: dpf
  residual_scale: 0.5
  n_envs: 64
  vec_env: batched
  selection: v1-score
  eval_freq: 100000
  checkpoint_freq: 100000
  params:
    n_steps: 256
    batch_size: 1024
    n_epochs: 5
    gamma: 0.995
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.5)"
eval:
  suites: [tower_v1_val]
  episodes: null
