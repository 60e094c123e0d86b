algo: ppo
env_id: crane_rl/ShipCrane-v1
seed: 5
residual: null
env_kwargs:
  action_mode: target_offset
  reward:
    sway_shape: log
    sway_ref_deg: 1.0
noise_correlation_s: 0.0
action_repeat: 4
hyperparams:
  n_timesteps: 30000000
  policy: MlpPolicy
  n_envs: 64
  normalize: '{''norm_obs'': True, ''norm_reward'': True}'
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  gamma: 0.998
  gae_lambda: 0.99
  learning_rate: 0.0003
  ent_coef: 0.01
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-2.0)
  normalize_kwargs:
    clip_reward: 100000.0
resolved:
  n_timesteps: 30000000
  n_envs: 64
  policy: MlpPolicy
  vec_normalize:
    norm_obs: true
    norm_reward: true
    clip_reward: 100000.0
    gamma: 0.998
  model_kwargs:
    n_steps: 256
    batch_size: 1024
    n_epochs: 5
    gamma: 0.998
    gae_lambda: 0.99
    learning_rate: 0.0003
    ent_coef: 0.01
    clip_range: 0.2
    max_grad_norm: 0.5
    policy_kwargs:
      net_arch:
      - 64
      - 64
      log_std_init: -2.0
eval:
  every: 500000
  selection: v1-score
  suite: ship_v1_val
  scenario_ids:
  - ship_v1_val-000
  - ship_v1_val-001
  - ship_v1_val-002
  - ship_v1_val-003
  - ship_v1_val-004
  - ship_v1_val-005
  - ship_v1_val-006
  - ship_v1_val-007
  - ship_v1_val-008
  - ship_v1_val-009
  - ship_v1_val-010
  - ship_v1_val-011
  - ship_v1_val-012
  - ship_v1_val-013
  - ship_v1_val-014
  - ship_v1_val-015
  - ship_v1_val-016
  - ship_v1_val-017
  - ship_v1_val-018
  - ship_v1_val-019
  - ship_v1_val-020
  - ship_v1_val-021
  - ship_v1_val-022
  - ship_v1_val-023
  - ship_v1_val-024
  - ship_v1_val-025
  - ship_v1_val-026
  - ship_v1_val-027
  - ship_v1_val-028
  - ship_v1_val-029
  - ship_v1_val-030
  - ship_v1_val-031
  - ship_v1_val-032
  - ship_v1_val-033
  - ship_v1_val-034
  - ship_v1_val-035
  - ship_v1_val-036
  - ship_v1_val-037
  - ship_v1_val-038
  - ship_v1_val-039
  - ship_v1_val-040
  - ship_v1_val-041
  - ship_v1_val-042
  - ship_v1_val-043
  - ship_v1_val-044
  - ship_v1_val-045
  - ship_v1_val-046
  - ship_v1_val-047
  - ship_v1_val-048
  - ship_v1_val-049
  - ship_v1_val-050
  - ship_v1_val-051
  - ship_v1_val-052
  - ship_v1_val-053
  - ship_v1_val-054
  - ship_v1_val-055
  - ship_v1_val-056
  - ship_v1_val-057
  - ship_v1_val-058
  - ship_v1_val-059
  - ship_v1_val-060
  - ship_v1_val-061
  - ship_v1_val-062
  - ship_v1_val-063
checkpoint_every: 100000
cli:
  algo: ppo
  env_id: crane_rl/ShipCrane-v1
  seed: 5
  residual: false
  residual_base: dpf
  residual_scale: 0.5
  residual_filter_s: 0.0
  action_repeat: 4
  timesteps: 30000000
  n_envs: 64
  vec_env: batched
  stagger_resets: false
  noise_correlation_s: 0.0
  run_dir: /work/main/runs/campaign/ship_scratch_ppo_held4_3e7/ppo/ShipCrane-v1/seed5
  resume: true
  hyperparams: null
  params:
    n_steps: 256
    batch_size: 1024
    n_epochs: 5
    gamma: 0.998
    gae_lambda: 0.99
    ent_coef: 0.01
    normalize_kwargs:
      clip_reward: 100000.0
    policy_kwargs: dict(net_arch=[64, 64], log_std_init=-2.0)
  env_kwargs:
    action_mode: target_offset
    reward:
      sway_shape: log
      sway_ref_deg: 1.0
  eval_episodes: null
  selection: v1-score
  eval_freq: 500000
  checkpoint_freq: 100000
  progress: false
  export_weights: /work/main/runs/campaign/ship_scratch_ppo_held4_3e7/ppo/ShipCrane-v1/seed5/weights
  verbose: 0
