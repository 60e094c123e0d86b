# Campaign entry 6 (issue 15, results/campaign/PLAN.md): SAC from scratch on both cranes, 3 seeds x 5e5
# env steps (one PyBullet env: SAC is bound by its gradient steps, and the batched backend pays off only
# with many sub-envs), the packaged hyperparameters, selected by the IQM v1 val score (batched backend),
# checkpointed (with the replay buffer) every 5e4 steps.
#   nice -n 15 crane-rl sweep configs/sweeps/campaign_scratch_sac.yaml --workers 1
name: campaign_scratch_sac
out: runs/campaign/scratch_sac
algos: [sac]
envs: [crane_rl/TowerCrane-v1, crane_rl/ShipCrane-v1]
seeds: [0, 1, 2]
residual: [false]
timesteps: 500000
train_args:
  n_envs: 1
  vec_env: dummy
  selection: v1-score
  eval_freq: 25000
  checkpoint_freq: 50000
eval:
  suites: [tower_v1_val, ship_v1_val]
  episodes: null
