# Campaign entry 14, continued (issue 15, results/campaign/PLAN.md, "Protocol": a seed that has
# not plateaued at its budget is continued under a new config): candidate 14's recipe
# (configs/sweeps/campaign_ship_scratch_ppo_gl099_ent.yaml) to 1e7 env steps, for the seeds whose val
# score was still rising at 5e6 (python tools/campaign_status.py runs/campaign/ship_scratch_ppo_gl099_ent;
# seeds 0, 1 and 3: gains 0.126, 0.119 and 0.259 over their last fifth; seed 2 plateaued, 0.004; seed 4,
# trained later, plateaued at 5e6 too, see results/campaign/PLAN.md). Start it from the 5e6-step runs, whose
# folders it resumes (without the old job's markers, which name the 5e6-step fingerprint):
#   for d in ppo/ShipCrane-v1/seed{0,1,3}; do mkdir -p runs/campaign/ship_scratch_ppo_gl099_ent_1e7/$(dirname $d)
#   cp -r runs/campaign/ship_scratch_ppo_gl099_ent/$d runs/campaign/ship_scratch_ppo_gl099_ent_1e7/$d
#   rm -rf runs/campaign/ship_scratch_ppo_gl099_ent_1e7/$d/{job.json,train.json,done.json,weights}; done
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo_gl099_ent_1e7.yaml --workers 2
# runs/ does not survive a session: on a new machine retrain the 5e6-step seeds first (bit-reproducible).
name: campaign_ship_scratch_ppo_gl099_ent_1e7
out: runs/campaign/ship_scratch_ppo_gl099_ent_1e7
algos: [ppo]
envs: [crane_rl/ShipCrane-v1]
seeds: [0, 1, 3]
residual: [false]
timesteps: 10000000
train_args:
  n_envs: 64
  vec_env: batched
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
