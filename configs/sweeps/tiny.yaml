# Tiny sweep (smoke test / CI budget): 2 algorithms x 1 env x 2 seeds, 128 env steps each on short
# (2 s) episodes, evaluated on 1 scenario of tower_quick (a partial result). Seconds per job.
#   crane-rl sweep tiny                          # local process pool, 1 worker
#   crane-rl sweep tiny --backend ray --address local
name: tiny
algos: [ppo, sac]
envs: [crane_rl/TowerCrane-v0]
seeds: [0, 1]
residual: [false]
timesteps: 128
train_args:
  env_kwargs: {episode_s: 2.0}
  eval_episodes: 0          # no validation episodes during training
  n_envs: 1
  vec_env: dummy
algo_args:                  # per-algorithm crane-rl train flags, merged over train_args
  ppo:
    params: {n_steps: 64, batch_size: 64, n_epochs: 2, policy_kwargs: "dict(net_arch=[16, 16])"}
  sac:
    params: {learning_starts: 64, batch_size: 32, buffer_size: 1000, policy_kwargs: "dict(net_arch=[16, 16])"}
eval:
  suites: [tower_quick]
  episodes: 1
