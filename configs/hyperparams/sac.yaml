# SAC hyperparameters for crane-rl, in rl-zoo3's format (keyed by env id), so this file also works
# with rl-zoo3:  python -m rl_zoo3.train --algo sac --env crane_rl/ShipCrane-v0 --gym-packages crane_rl \
#                  -conf crane_rl/configs/hyperparams/sac.yaml
# crane-rl train reads it through importlib.resources (crane_rl.configs/hyperparams/sac.yaml).
# Residual runs (crane-rl train --residual) use the same entries.
# n_timesteps is deliberately small: the published entries (results/models/) are 3 seeds x
# {plain, residual} per env trained within about one hour on the 2-core dev machine, one
# core per run (torch 1 thread). Measured throughput there (shared machine): PPO ~500-900
# env steps/s; SAC with train_freq 4 / gradient_steps 2 and [128, 128] nets ~100-200.
# Raise n_timesteps (e.g. --params n_timesteps=1e6) for serious experiments.
# ShipCraneResonance-v0 episodes are 3000 steps (~6 s): use --eval-episodes 2 there (one fixed scenario).
# The buffer (1e5) holds the whole run.

crane_rl/TowerCrane-v0: &tower
  n_timesteps: !!float 1e4
  policy: 'MlpPolicy'
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  learning_rate: !!float 3e-4
  train_freq: 4
  gradient_steps: 2
  gamma: 0.99
  tau: 0.005
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[128, 128])"

crane_rl/ShipCrane-v0: &ship
  n_timesteps: !!float 1e4
  policy: 'MlpPolicy'
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  learning_rate: !!float 3e-4
  train_freq: 4
  gradient_steps: 2
  gamma: 0.99
  tau: 0.005
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[128, 128])"

crane_rl/ShipCraneResonance-v0: &resonance
  n_timesteps: !!float 4e4
  policy: 'MlpPolicy'
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  learning_rate: !!float 3e-4
  train_freq: 1
  gradient_steps: 1
  gamma: 0.99
  tau: 0.005
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[256, 256])"

# Benchmark v1's ids (same envs, v1's contract: see the env cards' Version History) start from the
# v0 entries.
crane_rl/TowerCrane-v1: *tower
crane_rl/ShipCrane-v1: *ship
crane_rl/ShipCraneResonance-v1: *resonance
