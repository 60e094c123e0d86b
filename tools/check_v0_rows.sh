#!/usr/bin/env bash
# Re-evaluate every published v0 leaderboard row into a scratch folder and require each per-episode
# CSV to equal the committed one byte for byte (exit 1 and the differing files otherwise).
#
#   bash tools/check_v0_rows.sh [WORKERS] [PUBLISHED] [SUITE/RUN ...]
#
# PUBLISHED is the committed v0 results folder (default results/v0/eval); SUITE/RUN names (e.g.
# tower_test/zero) restrict the check to those rows. About 15-30 min on 2 cores for all of them.
set -euo pipefail
workers="${1:-2}"
published="${2:-results/v0/eval}"
shift $(( $# > 2 ? 2 : $# ))
if [ $# -gt 0 ]; then rows=("$@"); else rows=(); for csv in "$published"/*/*.csv; do rows+=("$(basename "$(dirname "$csv")")/$(basename "$csv" .csv)"); done; fi
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
for row in "${rows[@]}"; do
  csv="$published/$row.csv"
  suite="${row%%/*}"
  run="${row#*/}"
  policy="$(python -c 'import csv, sys; print(next(csv.DictReader(open(sys.argv[1])))["policy"])' "$csv")"
  label="$(python -c 'import csv, sys; print(next(csv.DictReader(open(sys.argv[1])))["label"])' "$csv")"
  seed="$(python -c 'import csv, sys; print(next(csv.DictReader(open(sys.argv[1])))["seed_label"])' "$csv")"
  crane-rl evaluate "$policy" --suite "$suite" --workers "$workers" --out "$scratch" --no-progress \
    --label "$label" ${seed:+--seed-label "$seed"} > /dev/null
  cmp -s "$csv" "$scratch/$suite/$run.csv" && echo "same      $suite/$run" || echo "DIFFERENT $suite/$run"
done | tee "$scratch/report.txt"
! grep -q DIFFERENT "$scratch/report.txt"
