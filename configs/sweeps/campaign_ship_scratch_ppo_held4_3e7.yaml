# Campaign candidate 20, continued (issue 15, results/campaign/PLAN.md, "Protocol": a seed that has not plateaued
# at its budget is continued under a new config): candidate 20's recipe (configs/sweeps/campaign_ship_scratch_ppo_held4.yaml)
# to 3e7 env steps, for the seeds whose val score was still rising at 2.5e7 (python tools/campaign_status.py
# runs/campaign/ship_scratch_ppo_held4_2.5e7; seed 3: a gain of 0.039 over its last fifth, seed 5: 0.027). Start it from the 2.5e7-step
# runs, whose folders it resumes (without the old job's markers, which name the 2.5e7-step fingerprint):
#   for d in ppo/ShipCrane-v1/seed3 ppo/ShipCrane-v1/seed5; do mkdir -p runs/campaign/ship_scratch_ppo_held4_3e7/$(dirname $d)
#   cp -r runs/campaign/ship_scratch_ppo_held4_2.5e7/$d runs/campaign/ship_scratch_ppo_held4_3e7/$d
#   rm -rf runs/campaign/ship_scratch_ppo_held4_3e7/$d/{job.json,train.json,done.json,weights}; done
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo_held4_3e7.yaml --workers 1
# Without runs/ (a new session), restore the folder from results/campaign/in_progress/ship_scratch_ppo_held4_3e7/.
name: campaign_ship_scratch_ppo_held4_3e7
out: runs/campaign/ship_scratch_ppo_held4_3e7
algos: [ppo]
envs: [crane_rl/ShipCrane-v1]
seeds: [3, 5]
residual: [false]
timesteps: 30000000
train_args:
  n_envs: 64
  vec_env: batched
  action_repeat: 4
  env_kwargs:
    action_mode: target_offset
    reward: {sway_shape: log, sway_ref_deg: 1.0}
  selection: v1-score
  eval_freq: 500000
  checkpoint_freq: 100000
  params:
    n_steps: 256
    batch_size: 1024
    n_epochs: 5
    gamma: 0.998
    gae_lambda: 0.99
    ent_coef: 0.01
    normalize_kwargs: {clip_reward: 100000.0}
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
eval:
  suites: [ship_v1_val]
  episodes: null
