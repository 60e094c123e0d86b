# Campaign entry 5, tower half (issue 15, results/campaign/PLAN.md): PPO from scratch on TowerCrane-v1,
# 3 seeds x 5e6 env steps, action_mode target_offset (the policy sets the suspension point's offset from
# the operator's target, tracked as DPF tracks its own; learnability.md: 0.75 after 1e5 steps where the
# rate mode ended at 0.00), 64 batched envs (the batched backend has both action modes), selected by the
# IQM v1 score on all of tower_v1_val every 1e5 steps, checkpointed every 1e5 steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_tower_scratch_ppo.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# The recipe is entry 1's rollout (64 envs x 256 steps, batch 1024, 5 epochs, lr 3e-4) with gamma 0.995
# and log_std_init -1; its one-seed check (runs/scratch/T_offset_b1024, 1e6 steps, PLAN.md's campaign log)
# rose from -0.04 to 1.01 on tower_v1_val and was still rising. 3 seeds (the issue's minimum for an
# entry that claims nothing): its sign changes (3.1 per s on val at 1e6 steps, DPF 0.51) rule out a
# claim; the filtered version (campaign_tower_scratch_ppo_filtered.yaml) is the one with 5 seeds.
name: campaign_tower_scratch_ppo
out: runs/campaign/tower_scratch_ppo
algos: [ppo]
envs: [crane_rl/TowerCrane-v1]
seeds: [0, 1, 2]
residual: [false]
timesteps: 5000000
train_args:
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
