# Campaign entry 1 (issue 15, results/campaign/PLAN.md): residual PPO on tuned DPF, TowerCrane-v1,
# 5 seeds x 5e6 env steps on the batched backend, selected by the IQM v1 score on all of
# tower_v1_val (scores.csv every 1e5 steps), checkpointed every 1e5 steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_tower_residual_ppo.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# 64 batched envs x 256 steps (16384 samples per update, 5 epochs of batch 1024): with 8 envs x 256 the
# val score drifted from 1.062 to 0.998 in 4e5 steps (the first launch of this entry, abandoned); with
# 64 it held 1.061-1.064 over 5e5 steps at ~2700 env steps/s (results/campaign/recipe_checks.md). gamma 0.995 (a 10 s
# horizon at 20 Hz, 5 periods of the 2 s tower pendulum) and log_std_init -2.5: learnability.md.
# Jobs evaluate their selected model on the val suite only: the test, ood and robust suites are
# opened once, after the entry to compare has been chosen on val (PLAN.md).
name: campaign_tower_residual_ppo
out: runs/campaign/tower_residual_ppo_n64
algos: [ppo]
envs: [crane_rl/TowerCrane-v1]
seeds: [0, 1, 2, 3, 4]
residual: [true]
timesteps: 5000000
train_args:
  residual_base: dpf-tuned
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
