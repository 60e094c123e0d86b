# crane-rl suite 'tower_v1_train': the training DISTRIBUTION (the env's own sampler), not a frozen list.
name: tower_v1_train
kind: sampler
env_id: crane_rl/TowerCrane-v1
crane: tower
split: train
description: 'training distribution: the env samples a fresh scenario at every reset from its np_random; not a list. Use reset
  seeds below 1000000 (the frozen suites'' episode seeds start at 1100000).'
sampler:
  function: crane_rl.tasks.scenarios:sample_tower_scenario
  params:
    duration_s: 20.0
    trolley_range:
    - 0.4
    - 1.016
