algo: ppo
env_id: crane_rl/TowerCrane-v1
seed: 6
residual: null
env_kwargs:
  action_mode: target_offset
noise_correlation_s: 0.0
action_repeat: 4
hyperparams:
  n_timesteps: 5000000
  policy: MlpPolicy
  n_envs: 64
  normalize: '{''norm_obs'': True, ''norm_reward'': True}'
  n_steps: 128
  batch_size: 64
  n_epochs: 8
  gamma: 0.995
  gae_lambda: 0.9718380755485792
  learning_rate: 2.7361221400237456e-05
  ent_coef: 0.0009963548717832086
  clip_range: 0.19325009894412484
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-0.8817696125454737)
resolved:
  n_timesteps: 5000000
  n_envs: 64
  policy: MlpPolicy
  vec_normalize:
    norm_obs: true
    norm_reward: true
    gamma: 0.995
  model_kwargs:
    n_steps: 128
    batch_size: 64
    n_epochs: 8
    gamma: 0.995
    gae_lambda: 0.9718380755485792
    learning_rate: 2.7361221400237456e-05
    ent_coef: 0.0009963548717832086
    clip_range: 0.19325009894412484
    max_grad_norm: 0.5
    policy_kwargs:
      net_arch:
      - 64
      - 64
      log_std_init: -0.8817696125454737
eval:
  every: 100000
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
checkpoint_every: 100000
cli:
  algo: ppo
  env_id: crane_rl/TowerCrane-v1
  seed: 6
  residual: false
  residual_base: dpf
  residual_scale: 0.5
  residual_filter_s: 0.0
  action_repeat: 4
  timesteps: 5000000
  n_envs: 64
  vec_env: batched
  stagger_resets: false
  noise_correlation_s: 0.0
  run_dir: /work/main/runs/campaign/tower_scratch_ppo_held4/ppo/TowerCrane-v1/seed6
  resume: false
  hyperparams: null
  params:
    n_steps: 128
    batch_size: 64
    n_epochs: 8
    gamma: 0.995
    gae_lambda: 0.9718380755485792
    learning_rate: 2.7361221400237456e-05
    ent_coef: 0.0009963548717832086
    clip_range: 0.19325009894412484
    policy_kwargs: dict(net_arch=[64, 64], log_std_init=-0.8817696125454737)
  env_kwargs:
    action_mode: target_offset
  eval_episodes: null
  selection: v1-score
  eval_freq: 100000
  checkpoint_freq: 100000
  progress: false
  export_weights: /work/main/runs/campaign/tower_scratch_ppo_held4/ppo/TowerCrane-v1/seed6/weights
  verbose: 0
