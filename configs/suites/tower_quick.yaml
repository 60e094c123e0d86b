# crane-rl evaluation suite 'tower_quick': FROZEN. Generated once by
# crane_rl.suites.generate_suites(seed=20240611) and committed; never regenerated at
# evaluation time. Editing this file changes its hash and invalidates stored results.
name: tower_quick
kind: frozen
env_id: crane_rl/TowerCrane-v0
crane: tower
split: quick
description: smoke-test suite (a few scenarios from the training distribution, disjoint from val/test)
generator:
  function: crane_rl.suites:generate_suites
  seed: 20240611
  spawn_key: 14
  episode_seed_base: 1400000
scenarios:
- scenario_id: tower_quick-000
  seed: 1400000
  duration_s: 20.0
  task: trolley
  jib0_deg: -88.6697
  trolley0: 0.8872
  rotation_deg: -59.2119
  trolley_target: 0.9225
  cable_length: 1.0997
  payload_mass: 1.1023
  sway_in0_deg: 3.3714
  sway_out0_deg: 6.1322
  gust_force: 2.6782
  gust_heading_deg: 259.4562
  gust_start_s: 10.9254
  gust_duration_s: 1.796
  sensor_noise_deg: 0.0653
- scenario_id: tower_quick-001
  seed: 1400001
  duration_s: 20.0
  task: rotate
  jib0_deg: 64.1795
  trolley0: 0.4923
  rotation_deg: -39.8813
  trolley_target: 0.672
  cable_length: 0.605
  payload_mass: 1.5154
  sway_in0_deg: -7.7619
  sway_out0_deg: 2.0416
  gust_force: 0.0
  gust_heading_deg: 29.7764
  gust_start_s: 4.4182
  gust_duration_s: 1.6904
  sensor_noise_deg: 0.1841
- scenario_id: tower_quick-002
  seed: 1400002
  duration_s: 20.0
  task: trolley
  jib0_deg: 11.74
  trolley0: 0.979
  rotation_deg: -106.9408
  trolley_target: 0.6151
  cable_length: 0.8222
  payload_mass: 1.3676
  sway_in0_deg: -2.8734
  sway_out0_deg: 5.8563
  gust_force: 0.0
  gust_heading_deg: 186.3865
  gust_start_s: 3.948
  gust_duration_s: 1.241
  sensor_noise_deg: 0.0733
