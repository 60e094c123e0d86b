# crane-rl evaluation suite 'ship_quick': FROZEN. Generated once by
# crane_rl.suites.generate_suites(seed=20240611) and committed; never regenerated at
# evaluation time. Editing this file changes its hash and invalidates stored results.
name: ship_quick
kind: frozen
env_id: crane_rl/ShipCrane-v0
crane: ship
split: quick
description: smoke-test suite (a few scenarios from the training distribution, disjoint from val/test)
generator:
  function: crane_rl.suites:generate_suites
  seed: 20240611
  spawn_key: 24
  episode_seed_base: 2400000
scenarios:
- scenario_id: ship_quick-000
  seed: 2400000
  duration_s: 120.0
  sea: irregular
  sea_state: 3
  hs: 0.9767
  tp: 4.7031
  heading_deg: 188.0069
  gamma: 3.3
  sea_seed: 1261365901
  roll_amp_deg: 2.0
  pitch_amp_deg: 1.0
  heave_amp_m: 0.305
  motion_csv: null
  cable_length: 20.1845
  payload_mass: 18714.5408
  luff0_deg: 54.659
  slew0_deg: 13.4318
  task: hold
  task_amplitude_deg: 0.0
  task_period_s: 40.0
  sway_in0_deg: 3.4452
  sway_out0_deg: -3.8895
  sensor_noise_deg: 0.0585
- scenario_id: ship_quick-001
  seed: 2400001
  duration_s: 120.0
  sea: irregular
  sea_state: 3
  hs: 0.6091
  tp: 3.6769
  heading_deg: 260.0448
  gamma: 3.3
  sea_seed: 886649015
  roll_amp_deg: 2.0
  pitch_amp_deg: 1.0
  heave_amp_m: 0.305
  motion_csv: null
  cable_length: 32.6876
  payload_mass: 17080.8793
  luff0_deg: 53.2185
  slew0_deg: 34.6614
  task: hold
  task_amplitude_deg: 0.0
  task_period_s: 40.0
  sway_in0_deg: 0.3525
  sway_out0_deg: 4.8545
  sensor_noise_deg: 0.1264
