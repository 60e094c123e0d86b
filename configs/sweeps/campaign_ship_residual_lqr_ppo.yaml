# Campaign entry 8 (issue 15, results/campaign/PLAN.md): residual PPO on LQG (`lqr`), ShipCrane-v1, the
# residual's output low-passed (time constant 0.5 s), 5 seeds x 5e6 env steps on the batched backend,
# selected by the IQM v1 score on all of ship_v1_val (every 5e5 steps: a ship validation costs 1-3
# minutes on the 2 cores with two seeds training), checkpointed every 1e5 steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_residual_lqr_ppo.yaml --workers 2
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# The ship version of entry 7 (configs/sweeps/campaign_tower_residual_lqr_ppo.yaml: its recipe, why LQG,
# why the filter). On ship_v1_test LQG scores 1.34 against tuned DPF's 1.22 at DPF's 0.21 sign changes
# per s. The filter's 0.5 s is physical reasoning, not measured: about 17 deg of lag at the ship
# pendulum's 0.1 Hz (the tower's 0.2 s lags its 0.5 Hz by 32 deg). gamma 0.998 (a 25 s horizon at 20 Hz,
# 2-3 periods of the 8-12 s ship pendulum). The sway cost is the log one (reward sway_shape log, 1 deg):
# with the quadratic cost the shaped return is ruled by the few seas where every policy reaches the
# 80 deg limit (ship_v1_val: mean returns -6470 / -5077 / -4943 for zero / DPF / LQG, medians -73 /
# -8.8 / -5.0), and a 1e6-step check of this recipe on it held LQG's val score (1.389 -> 1.387) while
# its return rose; the log cost pays a relative reduction alike in every sea, as the score does.
# The base runs as one batched LQG (crane_rl.control.batched_lqg): about 17000 env steps/s at 64 envs
# against 1500 row by row. A first start (quadratic cost, row-by-row base) was stopped at 2e5 steps.
name: campaign_ship_residual_lqr_ppo
out: runs/campaign/ship_residual_lqr_ppo
algos: [ppo]
envs: [crane_rl/ShipCrane-v1]
seeds: [0, 1, 2, 3, 4]
residual: [true]
timesteps: 5000000
train_args:
  residual_base: lqr
  residual_scale: 0.5
  residual_filter_s: 0.5
  n_envs: 64
  vec_env: batched
  selection: v1-score
  eval_freq: 500000
  checkpoint_freq: 100000
  env_kwargs:
    reward: {w_track: 0.01, w_effort: 0.0, sway_shape: log, sway_ref_deg: 1.0}
  params:
    learning_rate: 0.0001
    n_steps: 256
    batch_size: 16384
    n_epochs: 1
    gamma: 0.998
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.5)"
eval:
  suites: [ship_v1_val]
  episodes: null
