# Campaign entry 6, tower half (issue 15, results/campaign/PLAN.md): SAC from scratch on TowerCrane-v1,
# 3 seeds x 5e5 env steps (the protocol's off-policy minimum), action_mode target_offset (as PPO from
# scratch, entry 5: the policy sets the suspension point's offset from the operator's target), one
# PyBullet env (SAC is bound by its gradient steps: a 2e4-step probe ran at 173 env steps/s with its
# validations, train_freq 4 / gradient_steps 2; results/campaign/PLAN.md), the packaged hyperparameters (configs/hyperparams/
# sac.yaml) with a replay buffer that holds the whole run, selected by the IQM v1 score on all of
# tower_v1_val every 2.5e4 steps, checkpointed (with the replay buffer) every 5e4 steps.
#   nice -n 10 crane-rl sweep configs/sweeps/campaign_tower_scratch_sac.yaml --workers 1
# Re-running the same command skips finished seeds and resumes a killed one from its last checkpoint.
# The ship's half is a separate config: it needs the ship's own reward (log sway cost), as entry 11.
name: campaign_tower_scratch_sac
out: runs/campaign/tower_scratch_sac
algos: [sac]
envs: [crane_rl/TowerCrane-v1]
seeds: [0, 1, 2]
residual: [false]
timesteps: 500000
train_args:
  n_envs: 1
  vec_env: dummy
  env_kwargs: {action_mode: target_offset}
  selection: v1-score
  eval_freq: 25000
  checkpoint_freq: 50000
  params:
    buffer_size: 500000
eval:
  suites: [tower_v1_val]
  episodes: null
