# Campaign candidate 18 (issue 15, results/campaign/PLAN.md; label ppo-offset-tuned): PPO from scratch on
# TowerCrane-v1 with the hyperparameters of trial 13 of the tower PPO Optuna study (crane-rl tune over
# configs/tune_spaces.yaml's PPO space, base configs/hyperparams/ppo_tower_scratch.yaml = entry 5's recipe,
# 1e6-step trials on training seed 0, objective the mean IQM v1 score on tower_v1_val of the validations
# from 5e5 steps on): 1.025 on seed 0 (third of the study); re-checked on seeds 1 and 2 at the study's budget
# (tools/recheck_trials.py, results/campaign/tune/ppo-TowerCrane-v1/recheck.md) it scored 1.027 / 1.034, the
# best of the three re-checked trials, where entry 5's recipe scored 0.938 / 0.935. Against entry 5: 128 steps
# per env per rollout (256), mini-batches of 64 (1024), 8 epochs (5), gamma 0.995 (the same), GAE lambda 0.972
# (0.95), learning rate 2.7e-5 (3e-4), ent_coef 1.0e-3 (0), clip 0.193 (0.2), log_std_init -0.882 (-1).
# Env, action mode and selection as entry 5's; seeds 1-5, not the study's seed 0 (1-3 first; 4 and 5 added when the
# three pooled above entry 5 on PyBullet tower_v1_val, 1.083 against 1.066, by its rule). tests/test_sweep.py pins
# these params to the trial's file (results/campaign/tune/ppo-TowerCrane-v1/trial13_hyperparams.yaml).
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_tower_scratch_ppo_tuned.yaml --workers 2
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
name: campaign_tower_scratch_ppo_tuned
out: runs/campaign/tower_scratch_ppo_tuned
algos: [ppo]
envs: [crane_rl/TowerCrane-v1]
seeds: [1, 2, 3, 4, 5]
residual: [false]
timesteps: 5000000
train_args:
  n_envs: 64
  vec_env: batched
  env_kwargs: {action_mode: target_offset}
  selection: v1-score
  eval_freq: 100000
  checkpoint_freq: 100000
  params:
    n_steps: 128
    batch_size: 64
    n_epochs: 8
    gamma: 0.995
    gae_lambda: 0.9718380755485792
    learning_rate: 2.7361221400237456e-05
    ent_coef: 0.0009963548717832086
    clip_range: 0.19325009894412484
    policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-0.8817696125454737)"
eval:
  suites: [tower_v1_val]
  episodes: null
