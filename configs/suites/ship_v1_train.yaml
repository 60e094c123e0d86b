# crane-rl suite 'ship_v1_train': the training DISTRIBUTION (the env's own sampler), not a frozen list.
name: ship_v1_train
kind: sampler
env_id: crane_rl/ShipCrane-v1
crane: ship
split: train
description: 'training distribution: the env samples a fresh scenario at every reset from its np_random; not a list. Use reset
  seeds below 1000000 (the frozen suites'' episode seeds start at 1100000).'
sampler:
  function: crane_rl.tasks.scenarios:sample_ship_scenario
  params:
    duration_s: 120.0
    sea_states:
    - 3
    - 4
    - 5
    - 6
