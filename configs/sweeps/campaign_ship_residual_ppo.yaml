# Campaign entry 3 (issue 15, results/campaign/PLAN.md): residual PPO on tuned DPF, ShipCrane-v1,
# 5 seeds x 5e6 env steps on the batched backend, selected by the IQM v1 score on all of ship_v1_val
# (every 2.5e5 steps: a ship validation costs about a minute), checkpointed every 1e5 steps. gamma 0.998
# (a 25 s horizon at 20 Hz: 2-3 periods of the 8-12 s ship pendulum; not measured on the ship yet).
#   nice -n 15 crane-rl sweep configs/sweeps/campaign_ship_residual_ppo.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# 64 batched envs x 256 steps per update, batch 1024, 5 epochs: results/campaign/recipe_checks.md.
name: campaign_ship_residual_ppo
out: runs/campaign/ship_residual_ppo
algos: [ppo]
envs: [crane_rl/ShipCrane-v1]
seeds: [0, 1, 2, 3, 4]
residual: [true]
timesteps: 5000000
train_args:
  residual_base: dpf-tuned
  residual_scale: 0.5
  n_envs: 64
  vec_env: batched
  selection: v1-score
  eval_freq: 250000
  checkpoint_freq: 100000
  params:
    n_steps: 256
    batch_size: 1024
    n_epochs: 5
    gamma: 0.998
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.5)"
eval:
  suites: [ship_v1_val]
  episodes: null
