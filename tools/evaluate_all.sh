#!/usr/bin/env bash
# Evaluate every published benchmark-v1 leaderboard row on the current commit, then build the
# leaderboard (results/v1/).
#
#   bash tools/evaluate_all.sh [WORKERS] [--resume]
#
# Rows: the reference policies (zero, dpf, dpf-tuned, dpf-unfiltered) on the v1 val, test, ood and
# robust suites of both cranes, the model-based references (lqr, mpc, the privileged preview-mpc) on
# test, ood and robust, and every committed weights-only model
# (results/models/<entry>/<crane>/seed<N>) on its crane's v1 test, ood and robust suites, and on its
# val suite where the leaderboard has its val row. Each `crane-rl evaluate` writes its CSV/JSON
# atomically, so an interrupted run can simply be started again; with --resume it skips the rows
# already evaluated on this commit (tools/row_at_commit.py), so the whole re-evaluation can be spread
# over sessions from a checkout of one fixed commit (results/campaign/PLAN.md, "What the next session
# should do first"; results/v1/one_commit.md). Many CPU-hours: on the 2-core dev machine of
# 2026-12-24 (third) a tower model's test, ood and robust rows took 41 s and a 64-episode ship
# suite 80 s on one worker (on 2026-12-22's, 220 s), for each of the models in results/models; the
# references took about 100 min alone on the older machine (the MPCs solve a QP every step).
# (The archived v0 rows: tools/check_v0_rows.sh.)
set -euo pipefail
shopt -s nullglob  # a crane without committed models has no model rows (not a row named by the pattern)
workers="${1:-2}"
resume="${2:-}"
[[ -z "$resume" || "$resume" == --resume ]] || { echo "evaluate_all: unknown option $resume (--resume)" >&2; exit 2; }
out=results/v1/eval
here="$(dirname "$0")"
row() {  # row POLICY SUITE: one leaderboard row, unless --resume and it is this commit's already
  if [[ -n "$resume" ]] && python "$here/row_at_commit.py" "$1" "$2" --out "$out" > /dev/null; then
    return
  fi
  crane-rl evaluate "$1" --suite "$2" --workers "$workers" --out "$out" --no-progress --force
}
for crane in tower ship; do
  for policy in zero dpf dpf-tuned dpf-unfiltered; do
    for split in val test ood robust; do
      row "$policy" "${crane}_v1_${split}"
    done
  done
  for policy in lqr mpc preview-mpc; do
    for split in test ood robust; do
      row "$policy" "${crane}_v1_${split}"
    done
  done
  for model in results/models/*/"$crane"/seed*; do
    entry="$(basename "$(dirname "$(dirname "$model")")")"
    if [[ -f "$out/${crane}_v1_val/$entry-$(basename "$model").json" ]]; then
      row "$model" "${crane}_v1_val"
    fi
    for split in test ood robust; do
      row "$model" "${crane}_v1_${split}"
    done
  done
done
crane-rl leaderboard --results "$out" --out results/v1
python "$here/leaderboard_table.py" results/v1/leaderboard.csv
