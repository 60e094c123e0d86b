# Campaign candidate 17 (issue 15, results/campaign/PLAN.md; label ppo-offset-log-tuned): PPO from scratch
# on ShipCrane-v1 with the hyperparameters of trial 13 of the ship PPO Optuna study (crane-rl tune over
# configs/tune_spaces.yaml's PPO space, base configs/hyperparams/ppo_ship_scratch.yaml = entry 14's
# recipe, 2e6-step trials on training seed 0, objective the best IQM v1 score on ship_v1_val): 1.167 at
# 2e6 steps and still rising (0.57 / 0.90 / 1.05 / 1.17 every 5e5), where entry 14's five seeds had
# reached 0.46 / 0.48 / 0.55 / 0.02 / 0.94 by 2e6. Against entry 14: learning rate 1.6e-4 (3e-4), 512
# steps per env per rollout (256), mini-batches of 256 (1024), 10 epochs (5), gamma 0.999 (0.998), GAE
# lambda 0.986 (0.99), clip 0.239 (0.2), ent_coef 2.9e-4 (0.01), log_std_init -0.90 (-2), [256, 256]
# ([64, 64]). Env, action mode, reward and selection as entry 14's. Seeds 1-5, not 0: the study chose
# these values on seed 0, so seed 0's val score carries the selection's luck; these seeds re-check it
# (tools/recheck_trials.py's purpose) while training the entry.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_ship_scratch_ppo_tuned.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
name: campaign_ship_scratch_ppo_tuned
out: runs/campaign/ship_scratch_ppo_tuned
algos: [ppo]
envs: [crane_rl/ShipCrane-v1]
seeds: [1, 2, 3, 4, 5]
residual: [false]
timesteps: 5000000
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
