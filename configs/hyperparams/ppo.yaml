# PPO hyperparameters for crane-rl, in rl-zoo3's format (keyed by env id), so this file also works
# with rl-zoo3:  python -m rl_zoo3.train --algo ppo --env crane_rl/ShipCrane-v0 --gym-packages crane_rl \
#                  -conf crane_rl/configs/hyperparams/ppo.yaml
# crane-rl train reads it through importlib.resources (crane_rl.configs/hyperparams/ppo.yaml).
# Residual runs (crane-rl train --residual) use the same entries.
# n_timesteps is deliberately small: the published entries (results/models/) are 3 seeds x
# {plain, residual} per env trained within about one hour on the 2-core dev machine, one
# core per run (torch 1 thread). Measured throughput there (shared machine): PPO ~500-900
# env steps/s; SAC with train_freq 4 / gradient_steps 2 and [128, 128] nets ~100-200.
# Raise n_timesteps (e.g. --params n_timesteps=1e6) for serious experiments.
# ShipCraneResonance-v0 episodes are 3000 steps (~6 s): use --eval-episodes 2 there (one fixed scenario).

crane_rl/TowerCrane-v0: &tower
  n_timesteps: !!float 1.2e5
  policy: 'MlpPolicy'
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64])"

crane_rl/ShipCrane-v0: &ship
  n_timesteps: !!float 8e4
  policy: 'MlpPolicy'
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 2048
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64])"

crane_rl/ShipCraneResonance-v0: &resonance
  n_timesteps: !!float 7e5
  policy: 'MlpPolicy'
  n_envs: 2
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64])"

# Benchmark v1's ids (same envs, v1's contract: see the env cards' Version History) start from the
# v0 entries.
crane_rl/TowerCrane-v1: *tower
crane_rl/ShipCrane-v1: *ship
crane_rl/ShipCraneResonance-v1: *resonance
