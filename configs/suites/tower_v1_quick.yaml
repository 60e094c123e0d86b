# crane-rl evaluation suite 'tower_v1_quick': FROZEN. Generated once by
# crane_rl.tasks.suites.generate_suites(seed=20261215) and committed; never regenerated at
# evaluation time. Editing this file changes its hash and invalidates stored results.
name: tower_v1_quick
kind: frozen
env_id: crane_rl/TowerCrane-v1
crane: tower
split: quick
description: smoke-test suite (a few scenarios from the training distribution, disjoint from val/test)
generator:
  function: crane_rl.tasks.suites:generate_suites
  seed: 20261215
  version: 1
  spawn_key: 34
  episode_seed_base: 3400000
scenarios:
- scenario_id: tower_v1_quick-000
  seed: 3400000
  duration_s: 20.0
  task: hold
  jib0_deg: -48.1488
  trolley0: 0.5397
  rotation_deg: 84.0082
  trolley_target: 0.8871
  cable_length: 1.0707
  payload_mass: 1.1611
  sway_in0_deg: -6.3223
  sway_out0_deg: -8.704
  gust_force: 1.3641
  gust_heading_deg: 58.6733
  gust_start_s: 3.8273
  gust_duration_s: 0.862
  sensor_noise_deg: 0.1047
  latency_steps: 0
  drive_lag_s: 0.0
  damping_scale: 1.0
  cable_length_error: 0.0
- scenario_id: tower_v1_quick-001
  seed: 3400001
  duration_s: 20.0
  task: trolley
  jib0_deg: 158.89
  trolley0: 0.637
  rotation_deg: -106.8924
  trolley_target: 0.4561
  cable_length: 1.098
  payload_mass: 1.0946
  sway_in0_deg: -3.1472
  sway_out0_deg: 6.1713
  gust_force: 0.7147
  gust_heading_deg: 228.978
  gust_start_s: 8.6345
  gust_duration_s: 0.624
  sensor_noise_deg: 0.0012
  latency_steps: 0
  drive_lag_s: 0.0
  damping_scale: 1.0
  cable_length_error: 0.0
- scenario_id: tower_v1_quick-002
  seed: 3400002
  duration_s: 20.0
  task: rotate_trolley
  jib0_deg: -11.8803
  trolley0: 0.8634
  rotation_deg: -84.6944
  trolley_target: 0.8514
  cable_length: 1.0855
  payload_mass: 1.4929
  sway_in0_deg: 5.8355
  sway_out0_deg: -9.3046
  gust_force: 0.0
  gust_heading_deg: 268.4412
  gust_start_s: 4.7995
  gust_duration_s: 0.6637
  sensor_noise_deg: 0.1371
  latency_steps: 0
  drive_lag_s: 0.0
  damping_scale: 1.0
  cable_length_error: 0.0
