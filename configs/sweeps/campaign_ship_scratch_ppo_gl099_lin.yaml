# Campaign candidate entry 13 (issue 15, results/campaign/PLAN.md; label ppo-offset-log-gl099-lin): entry
# 12's recipe (configs/sweeps/campaign_ship_scratch_ppo_gl099.yaml) with PPO's learning rate decayed
# linearly from 3e-4 to 0 over the 5e6 steps (rl-zoo3's lin_3e-4, the schedule of its tuned PPO
# entries) instead of a constant 3e-4. Why: entry 12's val score peaks and then falls by 0.1-0.3
# (seed 0: 0.78 at 2.5e6, 0.51 at 5e6; seed 3: 0.66 at 5.5e6, 0.40 at 1e7) while its policy's std
# shrinks and its steps grow (entry 11's collapse analysis); a constant clip range of 0.1 or a target
# KL slowed the learning without holding its peak. A decaying step lets the policy settle where it is.
# tests/test_sweep.py pins it to entry 12's recipe but for the learning rate.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo_gl099_lin.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint
# (the schedule is a function of the env steps done, so a resumed run continues it).
name: campaign_ship_scratch_ppo_gl099_lin
out: runs/campaign/ship_scratch_ppo_gl099_lin
algos: [ppo]
envs: [crane_rl/ShipCrane-v1]
seeds: [0, 1, 2, 3, 4]
residual: [false]
timesteps: 5000000
train_args:
  n_envs: 64
  vec_env: batched
  env_kwargs:
    action_mode: target_offset
    reward: {sway_shape: log, sway_ref_deg: 1.0}
  selection: v1-score
  eval_freq: 500000
  checkpoint_freq: 100000
  params:
    n_steps: 256
    batch_size: 1024
    n_epochs: 5
    gamma: 0.998
    gae_lambda: 0.99
    learning_rate: lin_3e-4
    normalize_kwargs: {clip_reward: 100000.0}
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
eval:
  suites: [ship_v1_val]
  episodes: null
