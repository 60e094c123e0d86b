# Campaign candidate 17, continued (issue 15, results/campaign/PLAN.md, "Protocol": a seed that has not
# plateaued at its budget is continued under a new config): candidate 17's recipe
# (configs/sweeps/campaign_ship_scratch_ppo_tuned.yaml) to 1e7 env steps, for the seeds whose val score
# was still rising at 5e6 (python tools/campaign_status.py runs/campaign/ship_scratch_ppo_tuned; seed 1:
# gain 0.036 over its last fifth, the rule's limit 0.02). Start it from the 5e6-step run, whose folder it
# resumes (without the old job's markers, which name the 5e6-step fingerprint):
#   for d in ppo/ShipCrane-v1/seed1; do mkdir -p runs/campaign/ship_scratch_ppo_tuned_1e7/$(dirname $d)
#   cp -r runs/campaign/ship_scratch_ppo_tuned/$d runs/campaign/ship_scratch_ppo_tuned_1e7/$d
#   rm -rf runs/campaign/ship_scratch_ppo_tuned_1e7/$d/{job.json,train.json,done.json,weights}; done
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo_tuned_1e7.yaml --workers 1
# runs/ does not survive a session: on a new machine retrain the 5e6-step seed first (bit-reproducible).
name: campaign_ship_scratch_ppo_tuned_1e7
out: runs/campaign/ship_scratch_ppo_tuned_1e7
algos: [ppo]
envs: [crane_rl/ShipCrane-v1]
seeds: [1]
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
    n_steps: 512
    batch_size: 256
    n_epochs: 10
    gamma: 0.999
    gae_lambda: 0.9864460280588316
    learning_rate: 0.00015754833947541732
    ent_coef: 0.00029244196309671745
    clip_range: 0.23926039725163556
    max_grad_norm: 0.5
    normalize_kwargs: {clip_reward: 100000.0}
    policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-0.899237118300575)"
eval:
  suites: [ship_v1_val]
  episodes: null
