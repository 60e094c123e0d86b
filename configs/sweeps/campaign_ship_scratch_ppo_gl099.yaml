# Campaign entry 12 (issue 15, results/campaign/PLAN.md; label ppo-offset-log-gl099): entry 11's recipe
# (configs/sweeps/campaign_ship_scratch_ppo.yaml: PPO from scratch on ShipCrane-v1, target_offset, log
# sway cost, log_std_init -2, no reward clipping, 64 batched envs, 5e6 steps, validated every 5e5) with
# GAE lambda 0.99 instead of 0.95 (about 5 s of credit at 20 Hz instead of 1 s, against the 8-12 s ship
# pendulum), and 5 seeds instead of 3: its single checks reached DPF's level on val (seed 1: 1.03 at
# 4e6 steps, PLAN.md, session of 2026-12-22), and a claim to match a reference needs 5 seeds.
# tests/test_sweep.py pins it to entry 11's recipe but for gae_lambda and the two seeds.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo_gl099.yaml --workers 2
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
name: campaign_ship_scratch_ppo_gl099
out: runs/campaign/ship_scratch_ppo_gl099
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
    normalize_kwargs: {clip_reward: 100000.0}
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
eval:
  suites: [ship_v1_val]
  episodes: null
