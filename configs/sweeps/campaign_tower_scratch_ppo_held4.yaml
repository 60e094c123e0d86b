# Campaign candidate 19 (issue 15, results/campaign/PLAN.md, session of 2026-12-24, second): PPO from scratch
# on TowerCrane-v1 with entry 18's recipe (the tower PPO study's trial 13: configs/sweeps/
# campaign_tower_scratch_ppo_tuned.yaml) and each decision held for 4 env steps (action_repeat), so that
# its correction changes at most 5 times per s (entry 18: 13.3 sign changes per s on tower_v1_test, DPF
# 0.57). K = 4 was chosen on the probes' seed-1 val curves (results/campaign/ppo_hold_probe/): the largest
# K whose best val by 2e6 env steps is within 0.01 of the recipe's at one decision per step. Its n_steps
# count decisions: 128 decisions = 512 env steps per env per rollout. 5 seeds (2-6: seed 1 chose K) x 5e6
# env steps on 64 batched envs, selected on all of tower_v1_val every 1e5 env steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_tower_scratch_ppo_held4.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
name: campaign_tower_scratch_ppo_held4
out: runs/campaign/tower_scratch_ppo_held4
algos: [ppo]
envs: [crane_rl/TowerCrane-v1]
seeds: [2, 3, 4, 5, 6]
residual: [false]
timesteps: 5000000
train_args:
  n_envs: 64
  vec_env: batched
  action_repeat: 4
  env_kwargs: {action_mode: target_offset}
  selection: v1-score
  eval_freq: 100000
  checkpoint_freq: 100000
  params:
    n_steps: 128
    batch_size: 64
    n_epochs: 8
    gamma: 0.995
    gae_lambda: 0.9718380755485792
    learning_rate: 2.7361221400237456e-05
    ent_coef: 0.0009963548717832086
    clip_range: 0.19325009894412484
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-0.8817696125454737)"
eval:
  suites: [tower_v1_val]
  episodes: null
