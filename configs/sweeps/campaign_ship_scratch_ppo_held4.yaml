# Campaign candidate 20 (issue 15, results/campaign/PLAN.md, session of 2026-12-24, third): PPO from scratch on
# ShipCrane-v1 with entry 14's recipe (configs/sweeps/campaign_ship_scratch_ppo_gl099_ent.yaml) and each decision
# held for 4 env steps (action_repeat), so that its correction changes at most 5 times per s. K = 4 was chosen on
# the probes' seed-1 PyBullet ship_v1_val rows (results/campaign/ship_hold_probe/): the smallest K whose sign
# changes per s are within 1.2x DPF's on val (K = 2: 0.39, K = 4: 0.24, DPF 0.20); the budget of 1e7 env steps by
# the K = 4 probe's val curve, still rising at 9e6 (1.143) where entry 14's seed 1 peaked at 5.5e6 and fell. Its
# n_steps count decisions: 256 decisions = 1024 env steps per env per rollout. 5 seeds (2-6: seed 1 chose K) x
# 1e7 env steps on 64 batched envs, selected on all of ship_v1_val every 5e5 env steps.
# tests/test_sweep.py pins it to entry 14's recipe but for the hold, the budget and the seeds.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo_held4.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
name: campaign_ship_scratch_ppo_held4
out: runs/campaign/ship_scratch_ppo_held4
algos: [ppo]
envs: [crane_rl/ShipCrane-v1]
seeds: [2, 3, 4, 5, 6]
residual: [false]
timesteps: 10000000
train_args:
  n_envs: 64
  vec_env: batched
  action_repeat: 4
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
