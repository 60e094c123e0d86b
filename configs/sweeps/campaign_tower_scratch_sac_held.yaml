# Campaign entry 6 on the tower, revised (issue 15, results/campaign/PLAN.md, session of 2026-12-24,
# second): SAC from scratch on TowerCrane-v1 with each decision held for 8 env steps (action_repeat:
# the probe of results/campaign/sac_probe/action_repeat/ took the packaged recipe from about 0.69 at one
# decision per step to about 1.0 at K = 8 on tower_v1_val). Otherwise entry 6's settings: action_mode
# target_offset, one PyBullet env, the packaged hyperparameters (configs/hyperparams/sac.yaml; their
# learning_starts, train_freq and buffer count decisions), 5 seeds x 5e5 env steps (the protocol's
# off-policy minimum; training seeds 1-5), selected by the IQM v1 score on all of tower_v1_val every
# 2.5e4 env steps, checkpointed (with the replay buffer) every 5e4 env steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_tower_scratch_sac_held.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
name: campaign_tower_scratch_sac_held
out: runs/campaign/tower_scratch_sac_held
algos: [sac]
envs: [crane_rl/TowerCrane-v1]
seeds: [1, 2, 3, 4, 5]
residual: [false]
timesteps: 500000
train_args:
  n_envs: 1
  vec_env: dummy
  action_repeat: 8
  env_kwargs: {action_mode: target_offset}
  selection: v1-score
  eval_freq: 25000
  checkpoint_freq: 50000
eval:
  suites: [tower_v1_val]
  episodes: null
