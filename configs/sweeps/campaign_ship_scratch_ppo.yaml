# Campaign entry 5, ship half (issue 15, results/campaign/PLAN.md): the tower's PPO from scratch
# (configs/sweeps/campaign_tower_scratch_ppo.yaml: target_offset, 64 batched envs, 64 x 256 steps per
# rollout, batch 1024, 5 epochs) on ShipCrane-v1, 3 seeds x 5e6 env steps, gamma 0.998 (a 25 s horizon
# for the 8-12 s ship pendulum, as entry 8), selected by the IQM v1 score on all of ship_v1_val every
# 5e5 steps (a ship validation costs 1-3 minutes), checkpointed every 1e5 steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo.yaml --workers 2
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# Not run yet, and not to be run on the default reward: the zero offset (a motion-compensated crane)
# scores 0.15 on ship_v1_val against the operator-only crane's 0 and DPF's 1, and a 1e6-step check of
# these settings fell to -0.34 while its return held: the ship's shaped return is ruled by the few
# seas where every policy reaches the sway limit (PLAN.md, session of 2026-12-17 (fourth)).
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
  env_kwargs: {action_mode: target_offset}
  selection: v1-score
  eval_freq: 500000
  checkpoint_freq: 100000
  params:
    n_steps: 256
    batch_size: 1024
    n_epochs: 5
    gamma: 0.998
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
eval:
  suites: [ship_v1_val]
  episodes: null
