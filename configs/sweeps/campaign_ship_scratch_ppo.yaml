# Campaign entry 11 (issue 15, results/campaign/PLAN.md; label ppo-offset-log): PPO from scratch on
# ShipCrane-v1 in the target_offset action mode, 3 seeds x 5e6 env steps on 64 batched envs (64 x 256
# steps per rollout, batch 1024, 5 epochs, lr 3e-4, as entry 5 on the tower), selected by the IQM v1
# score on all of ship_v1_val every 5e5 steps, checkpointed every 1e5 steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo.yaml --workers 2
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# What differs from entry 5's tower recipe, and why (PLAN.md, sessions of 2026-12-17 (fourth) to (sixth)):
# - the log sway cost (reward sway_shape log, 1 deg): on the quadratic cost the return is ruled by the
#   few seas where every policy reaches the 80 deg limit, and a 1e6-step check fell to -0.34 on val
#   while its return held;
# - gamma 0.998 (25 s at 20 Hz, 2-3 periods of the 8-12 s ship pendulum) and log_std_init -2 (of the
#   1e6-step checks the only one that rose: 0.51 on val at 5e5 steps);
# - VecNormalize without reward clipping (normalize_kwargs clip_reward 1e5): SB3's default clip of 10
#   can cut the v1 termination penalty (charged at once, it grows with the time left).
#   With it a 3e6-step check (seed 1) reached 0.71 on val at 2e6 steps, its critic's explained
#   variance rising from 0.0-0.7 to 0.9-0.98 after 1.5e6 steps; the earlier checks stopped at 7.5e5.
name: campaign_ship_scratch_ppo
out: runs/campaign/ship_scratch_ppo
algos: [ppo]
envs: [crane_rl/ShipCrane-v1]
seeds: [0, 1, 2]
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
    normalize_kwargs: {clip_reward: 100000.0}
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
eval:
  suites: [ship_v1_val]
  episodes: null
