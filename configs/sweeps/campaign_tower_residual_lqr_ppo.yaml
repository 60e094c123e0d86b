# Campaign entry 7 (issue 15, results/campaign/PLAN.md): residual PPO on LQG (`lqr`), TowerCrane-v1, with
# the residual's output low-passed (time constant 0.2 s), 5 seeds x 5e6 env steps on the batched backend,
# selected by the IQM v1 score on all of tower_v1_val (scores.csv every 1e5 steps), checkpointed every 1e5.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_tower_residual_lqr_ppo.yaml --workers 3
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# Why this entry: the goal's smoothness bound is 1.2x DPF's sign changes (DPF 0.51/s on tower_v1_val),
# and tuned DPF itself chatters at 0.89/s, so no residual on it can meet the bound; LQG scores 1.18 on
# val at 0.23/s. Why the filter: entry 1's residual chattered (2.5-5.4/s on val); low-passing its output
# after training (tools/probe_residual_filter.py) cut that to 0.9-1.1/s at 0.2 s and raised its score.
# Recipe: 64 envs x 256 steps, one epoch of one 16384-sample batch per rollout at learning rate 1e-4
# (recipe_checks.md's run E, without its critic warm-up), gamma 0.995, log_std_init -2.5, and run C's
# reward (tracking weight 0.01, no effort cost: closer to the score). Entry 1's 5 epochs of batch 1024
# (at lr 1e-4) fell from LQG's 1.181 to 0.90 / 1.12 in 8e5 steps on seeds 0 / 1, the mean val return
# falling monotonically (recipe/F_*.scores.csv): near LQG the critic explains little of the return
# (explained variance -0.4 to 0.5) and Adam's steps are a random walk that loses; one small step per
# rollout bounds how far it can walk.
# Jobs evaluate their selected model on the val suite only: the test, ood and robust suites are
# opened once, after the entry to compare has been chosen on val (PLAN.md).
name: campaign_tower_residual_lqr_ppo
out: runs/campaign/tower_residual_lqr_ppo
algos: [ppo]
envs: [crane_rl/TowerCrane-v1]
seeds: [0, 1, 2, 3, 4]
residual: [true]
timesteps: 5000000
train_args:
  residual_base: lqr
  residual_scale: 0.5
  residual_filter_s: 0.2
  n_envs: 64
  vec_env: batched
  selection: v1-score
  eval_freq: 100000
  checkpoint_freq: 100000
  env_kwargs:
    reward: {tracking_ref: 0.05, w_track: 0.01, w_effort: 0.0}
  params:
    learning_rate: 0.0001
    n_steps: 256
    batch_size: 16384
    n_epochs: 1
    gamma: 0.995
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.5)"
eval:
  suites: [tower_v1_val]
  episodes: null
