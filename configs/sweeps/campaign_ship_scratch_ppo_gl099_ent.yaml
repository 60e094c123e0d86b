# Campaign entry 14 (issue 15, results/campaign/PLAN.md; label ppo-offset-log-gl099-ent): entry
# 12's recipe (configs/sweeps/campaign_ship_scratch_ppo_gl099.yaml) with an entropy bonus, ent_coef 0.01
# instead of 0. Why: entry 12's seeds peak and then fall on val and on their own training return alike
# (seed 0's ep_rew_mean -239 at 3e6, -348 at 5e6) while the policy's std shrinks (0.15 -> 0.11); entry 11's
# collapse analysis found PPO's steps growing as the std narrows, and a clip range of 0.1, which held the
# std at 0.16, was stable but slow. The bonus holds the std up without slowing every step. A candidate
# that lin_3e-4 (entry 13) did not improve on two seeds.
# tests/test_sweep.py pins it to entry 12's recipe but for ent_coef.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo_gl099_ent.yaml --workers 2
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
name: campaign_ship_scratch_ppo_gl099_ent
out: runs/campaign/ship_scratch_ppo_gl099_ent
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
    ent_coef: 0.01
    normalize_kwargs: {clip_reward: 100000.0}
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
eval:
  suites: [ship_v1_val]
  episodes: null
