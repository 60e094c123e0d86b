# The benchmark grid: PPO and SAC, plain and residual on DPF, on both cranes, 3 seeds (24 jobs),
# at the packaged hyperparameters' budgets (configs/hyperparams/{ppo,sac}.yaml n_timesteps), each
# evaluated on the test and out-of-distribution suites of its crane.
#   crane-rl sweep example --workers 2                       # local
#   crane-rl sweep example --backend ray --address HOST:6379 # an existing Ray cluster
# Results: runs/sweeps/example/eval/<suite>/<algo>[-residual]-seed<N>.json (the leaderboard layout:
#   crane-rl leaderboard can read runs/sweeps/example/eval).
# Keys: name, out, algos, envs, seeds, residual, timesteps, train_args, algo_args, eval (crane_rl.evaluation.sweep).
name: example
out: runs/sweeps/example
algos: [ppo, sac]
envs: [crane_rl/ShipCrane-v0, crane_rl/TowerCrane-v0]
seeds: [0, 1, 2]
residual: [false, true]
timesteps: null             # null: the hyperparameter file's n_timesteps
train_args:                 # any other crane-rl train flag, without the dashes
  eval_episodes: 10
  residual_base: dpf
  residual_scale: 0.5
eval:
  suites: [ship_test, ship_ood, tower_test, tower_ood]
  episodes: null            # null: every scenario of the suite (a leaderboard result)
