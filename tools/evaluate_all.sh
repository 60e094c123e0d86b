#!/usr/bin/env bash
# Re-evaluate every published leaderboard row on the current commit, then rebuild the leaderboard.
#
#   bash tools/evaluate_all.sh [WORKERS]
#
# Rows: the reference policies (zero, dpf, dpf-tuned) on the val, test and ood suites of both
# cranes, and every committed weights-only model (results/models/<entry>/<crane>/seed<N>) on its
# crane's test and ood suites. Each `crane-rl evaluate` writes its CSV/JSON atomically, so an
# interrupted run can simply be started again. About 30 min on the 2-core dev machine.
set -euo pipefail
workers="${1:-2}"
for crane in ship tower; do
  for policy in zero dpf dpf-tuned; do
    for split in val test ood; do
      crane-rl evaluate "$policy" --suite "${crane}_${split}" --workers "$workers" --no-progress --force
    done
  done
  for model in results/models/*/"$crane"/seed*; do
    for split in test ood; do
      crane-rl evaluate "$model" --suite "${crane}_${split}" --workers "$workers" --no-progress --force
    done
  done
done
crane-rl leaderboard
