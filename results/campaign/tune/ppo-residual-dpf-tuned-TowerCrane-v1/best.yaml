# crane-rl tune, study ppo-residual-dpf-tuned-TowerCrane-v1: the best of its trials, trial 3, IQM v1 score 1.07124 on tower_v1_val (64 episodes),
# as an rl-zoo3 entry for configs/hyperparams/ppo.yaml. Trials trained 300000 env steps (n_envs 64, vec_env batched, seed 0);
# n_timesteps is the packaged entry's.
# residual on dpf-tuned: crane-rl train --residual --residual-base dpf-tuned --residual-scale 0.9583680042503799
crane_rl/TowerCrane-v1:
  n_timesteps: 120000.0
  policy: MlpPolicy
  n_envs: 64
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 1024
  batch_size: 2048
  n_epochs: 2
  gamma: 0.995
  gae_lambda: 0.9307452287403999
  learning_rate: 0.0001561315308585792
  ent_coef: 3.6751560117636745e-06
  clip_range: 0.21342882552554185
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-1.689758210919603)
