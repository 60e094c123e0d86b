#!/usr/bin/env bash
# Ship PPO with held decisions: entry 14's recipe (n_steps counts decisions), training seed 1 (entry 14's
# seed 1 reached 1.0736 by 5e6 at K = 1, validated every 5e5 as there), 5e6 env steps on 64 batched envs, K = $1.
set -euo pipefail
K="$1"; T="${2:-5000000}"
# run from the repository root, with the environment active: bash results/campaign/ship_hold_probe/run.sh K [TIMESTEPS]
nice -n 10 crane-rl train --algo ppo --env crane_rl/ShipCrane-v1 --seed 1 --action-repeat "$K" --timesteps "$T" \
  --n-envs 64 --vec-env batched \
  --env-kwargs '{"action_mode": "target_offset", "reward": {"sway_shape": "log", "sway_ref_deg": 1.0}}' \
  --eval-freq 500000 --checkpoint-freq 500000 --run-dir "runs/shipppohold/k$K" --verbose 0 \
  --params n_steps=256 batch_size=1024 n_epochs=5 gamma=0.998 gae_lambda=0.99 ent_coef=0.01 \
  'normalize_kwargs={clip_reward: 100000.0}' 'policy_kwargs=dict(net_arch=[64, 64], log_std_init=-2.0)' \
  $( [[ -d "runs/shipppohold/k$K/checkpoints" ]] && echo --resume )
