# crane-rl evaluation suite 'ship_v1_quick': FROZEN. Generated once by
# crane_rl.tasks.suites.generate_suites(seed=20261215) and committed; never regenerated at
# evaluation time. Editing this file changes its hash and invalidates stored results.
name: ship_v1_quick
kind: frozen
env_id: crane_rl/ShipCrane-v1
crane: ship
split: quick
description: smoke-test suite (a few scenarios from the training distribution, disjoint from val/test)
generator:
  function: crane_rl.tasks.suites:generate_suites
  seed: 20261215
  version: 1
  spawn_key: 44
  episode_seed_base: 4400000
scenarios:
- scenario_id: ship_v1_quick-000
  seed: 4400000
  duration_s: 120.0
  sea: irregular
  sea_state: 3
  hs: 0.8357
  tp: 3.4784
  heading_deg: 31.3532
  gamma: 3.3
  sea_seed: 1974463808
  roll_amp_deg: 2.0
  pitch_amp_deg: 1.0
  heave_amp_m: 0.305
  motion_csv: null
  cable_length: 30.792
  payload_mass: 23620.1869
  luff0_deg: 36.3483
  slew0_deg: -10.2309
  task: slew
  task_amplitude_deg: -38.192
  task_period_s: 78.0743
  sway_in0_deg: -2.4342
  sway_out0_deg: -0.8196
  sensor_noise_deg: 0.0259
  mru_noise: 0.0
  mru_bias: 0.0
  latency_steps: 0
  drive_lag_s: 0.0
  damping_scale: 1.0
  cable_length_error: 0.0
- scenario_id: ship_v1_quick-001
  seed: 4400001
  duration_s: 120.0
  sea: irregular
  sea_state: 4
  hs: 2.4875
  tp: 6.8138
  heading_deg: 298.0554
  gamma: 3.3
  sea_seed: 1642044778
  roll_amp_deg: 2.0
  pitch_amp_deg: 1.0
  heave_amp_m: 0.305
  motion_csv: null
  cable_length: 24.1865
  payload_mass: 21504.2143
  luff0_deg: 41.3172
  slew0_deg: 2.2845
  task: hold
  task_amplitude_deg: 0.0
  task_period_s: 40.0
  sway_in0_deg: -1.0752
  sway_out0_deg: 2.8456
  sensor_noise_deg: 0.1579
  mru_noise: 0.0
  mru_bias: 0.0
  latency_steps: 0
  drive_lag_s: 0.0
  damping_scale: 1.0
  cable_length_error: 0.0
