algo: sac
env_id: crane_rl/TowerCrane-v1
seed: 0
residual: null
env_kwargs:
  action_mode: target_offset
noise_correlation_s: 0.0
hyperparams:
  n_timesteps: 500000
  policy: MlpPolicy
  n_envs: 1
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  buffer_size: 500000
  learning_starts: 1000
  batch_size: 256
  learning_rate: 0.0003
  train_freq: 4
  gradient_steps: 2
  gamma: 0.99
  tau: 0.005
  ent_coef: auto
  policy_kwargs: dict(net_arch=[128, 128])
resolved:
  n_timesteps: 500000
  n_envs: 1
  policy: MlpPolicy
  vec_normalize:
    norm_obs: true
    norm_reward: false
    gamma: 0.99
  model_kwargs:
    buffer_size: 500000
    learning_starts: 1000
    batch_size: 256
    learning_rate: 0.0003
    train_freq: 4
    gradient_steps: 2
    gamma: 0.99
    tau: 0.005
    ent_coef: auto
    policy_kwargs:
      net_arch:
      - 128
      - 128
      use_sde: false
eval:
  every: 25000
  selection: v1-score
  suite: tower_v1_val
  scenario_ids:
  - tower_v1_val-000
  - tower_v1_val-001
  - tower_v1_val-002
  - tower_v1_val-003
  - tower_v1_val-004
  - tower_v1_val-005
  - tower_v1_val-006
  - tower_v1_val-007
  - tower_v1_val-008
  - tower_v1_val-009
  - tower_v1_val-010
  - tower_v1_val-011
  - tower_v1_val-012
  - tower_v1_val-013
  - tower_v1_val-014
  - tower_v1_val-015
  - tower_v1_val-016
  - tower_v1_val-017
  - tower_v1_val-018
  - tower_v1_val-019
  - tower_v1_val-020
  - tower_v1_val-021
  - tower_v1_val-022
  - tower_v1_val-023
  - tower_v1_val-024
  - tower_v1_val-025
  - tower_v1_val-026
  - tower_v1_val-027
  - tower_v1_val-028
  - tower_v1_val-029
  - tower_v1_val-030
  - tower_v1_val-031
  - tower_v1_val-032
  - tower_v1_val-033
  - tower_v1_val-034
  - tower_v1_val-035
  - tower_v1_val-036
  - tower_v1_val-037
  - tower_v1_val-038
  - tower_v1_val-039
  - tower_v1_val-040
  - tower_v1_val-041
  - tower_v1_val-042
  - tower_v1_val-043
  - tower_v1_val-044
  - tower_v1_val-045
  - tower_v1_val-046
  - tower_v1_val-047
  - tower_v1_val-048
  - tower_v1_val-049
  - tower_v1_val-050
  - tower_v1_val-051
  - tower_v1_val-052
  - tower_v1_val-053
  - tower_v1_val-054
  - tower_v1_val-055
  - tower_v1_val-056
  - tower_v1_val-057
  - tower_v1_val-058
  - tower_v1_val-059
  - tower_v1_val-060
  - tower_v1_val-061
  - tower_v1_val-062
  - tower_v1_val-063
checkpoint_every: 50000
cli:
  algo: sac
  env_id: crane_rl/TowerCrane-v1
  seed: 0
  residual: false
  residual_base: dpf
  residual_scale: 0.5
  residual_filter_s: 0.0
  timesteps: 500000
  n_envs: 1
  vec_env: dummy
  stagger_resets: false
  noise_correlation_s: 0.0
  run_dir: /work/main/runs/campaign/tower_scratch_sac/sac/TowerCrane-v1/seed0
  resume: false
  hyperparams: null
  params:
    buffer_size: 500000
  env_kwargs:
    action_mode: target_offset
  eval_episodes: null
  selection: v1-score
  eval_freq: 25000
  checkpoint_freq: 50000
  progress: false
  export_weights: /work/main/runs/campaign/tower_scratch_sac/sac/TowerCrane-v1/seed0/weights
  verbose: 0
