#!/usr/bin/env bash
# Evaluate every published benchmark-v1 leaderboard row on the current commit, then build the
# leaderboard (results/v1/).
#
#   bash tools/evaluate_all.sh [WORKERS]
#
# Rows: the reference policies (zero, dpf, dpf-tuned, dpf-unfiltered) on the v1 val, test, ood and
# robust suites of both cranes, the model-based references (lqr, mpc, the privileged preview-mpc) on
# test, ood and robust, and every committed weights-only model
# (results/models/<entry>/<crane>/seed<N>) on its crane's v1 test, ood and robust suites. Each
# `crane-rl evaluate` writes its CSV/JSON atomically, so an interrupted run can simply be started
# again. Many CPU-hours: on the 2-core dev machine one ship model's test, ood and robust rows take
# about 15 CPU-minutes (a 64-episode ship suite about 220 s on one worker, 2026-12-22), and
# results/models holds 37 ship and 36 tower models; the references took about 100 min alone (the MPCs
# solve a QP every step). (The archived v0 rows: tools/check_v0_rows.sh.)
set -euo pipefail
workers="${1:-2}"
out=results/v1/eval
for crane in tower ship; do
  for policy in zero dpf dpf-tuned dpf-unfiltered; do
    for split in val test ood robust; do
      crane-rl evaluate "$policy" --suite "${crane}_v1_${split}" --workers "$workers" --out "$out" --no-progress --force
    done
  done
  for policy in lqr mpc preview-mpc; do
    for split in test ood robust; do
      crane-rl evaluate "$policy" --suite "${crane}_v1_${split}" --workers "$workers" --out "$out" --no-progress --force
    done
  done
  for model in results/models/*/"$crane"/seed*; do
    for split in test ood robust; do
      crane-rl evaluate "$model" --suite "${crane}_v1_${split}" --workers "$workers" --out "$out" --no-progress --force
    done
  done
done
crane-rl leaderboard --results "$out" --out results/v1
python tools/leaderboard_table.py results/v1/leaderboard.csv
