# Campaign entry 10 (issue 15, results/campaign/PLAN.md): entry 9's filtered PPO from scratch on
# TowerCrane-v1 (target_offset, 64 batched envs, the same hyperparameters) with a shorter filter (0.1 s)
# and the reward's smoothness term on (reward w_smooth 1.0: w |a - a_prev|^2 per step), 3 seeds x 5e6
# env steps, selected by the IQM v1 score on all of tower_v1_val every 1e5 steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_tower_scratch_ppo_smooth.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# Why: entry 9 (filter 0.2 s, no smoothness term) learned to push through its filter (2.00 sign changes
# per s on tower_v1_test; the goal's bound is 1.2x DPF's, 0.68). The term charges what the filter only
# slows down. Its one-seed check without a filter (runs/scratch/T_offset_smooth1, 1e6 steps) scored
# 0.9575 on tower_v1_val at 0.95 sign changes per s, still rising; entry 5's check model low-passed
# 0.1 s after training scored 1.021 at 0.66 per s. (That check ran before a fix: a reward mapping then
# replaced the tower's 5 cm tracking scale by the default 1 m.) 3 seeds, the minimum for an entry that
# claims nothing: seed 0 chattered at 1.6 sign changes per s on val (the bound is 0.61 there), so this
# entry cannot make the goal's claim, and the ship's entries needed the cores.
name: campaign_tower_scratch_ppo_smooth
out: runs/campaign/tower_scratch_ppo_smooth
algos: [ppo]
envs: [crane_rl/TowerCrane-v1]
seeds: [0, 1, 2]
residual: [true]
timesteps: 5000000
train_args:
  residual_base: zero
  residual_scale: 1.0
  residual_filter_s: 0.1
  n_envs: 64
  vec_env: batched
  env_kwargs: {action_mode: target_offset, reward: {w_smooth: 1.0}}
  selection: v1-score
  eval_freq: 100000
  checkpoint_freq: 100000
  params:
    n_steps: 256
    batch_size: 1024
    n_epochs: 5
    gamma: 0.995
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
eval:
  suites: [tower_v1_val]
  episodes: null
