# Campaign entry 9 (issue 15, results/campaign/PLAN.md): entry 5's PPO from scratch on TowerCrane-v1
# (target_offset, 64 batched envs, the same hyperparameters) with its output low-passed (time constant
# 0.2 s), 5 seeds x 5e6 env steps, selected by the IQM v1 score on all of tower_v1_val every 1e5 steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_tower_scratch_ppo_filtered.yaml --workers 2
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# The filter is the residual's (crane_rl.baselines.residual.filter_gain): a residual of scale 1 on the
# zero policy is the policy itself, so the filtered policy is "--residual --residual-base zero
# --residual-scale 1 --residual-filter-s 0.2" (the actor's output layer starts at zero, as a fresh
# PPO's mean nearly does). Why: entry 5's check model chatters (3.1 sign changes per s on tower_v1_val,
# DPF 0.51); the same weights low-passed after training (tools/probe_residual_filter.py tower_v1_val)
# score 1.012 / 1.021 / 1.007 at 0 / 0.1 / 0.2 s with 3.12 / 0.66 / 0.53 sign changes per s, and
# the goal's bound is 1.2x DPF's (0.61 on val). 0.2 s is also the tower residual's (entry 7).
name: campaign_tower_scratch_ppo_filtered
out: runs/campaign/tower_scratch_ppo_filtered
algos: [ppo]
envs: [crane_rl/TowerCrane-v1]
seeds: [0, 1, 2, 3, 4]
residual: [true]
timesteps: 5000000
train_args:
  residual_base: zero
  residual_scale: 1.0
  residual_filter_s: 0.2
  n_envs: 64
  vec_env: batched
  env_kwargs: {action_mode: target_offset}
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
