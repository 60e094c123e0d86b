#!/usr/bin/env bash
# Land one finished campaign seed (results/campaign/PLAN.md, "Running and resuming"): its weights-only
# folder into results/models/, its run record (with the sweep's val rows) into results/campaign/, then
# (unless --no-eval) its evaluation on the crane's v1 test, ood and robust suites into results/v1/eval/.
#
#   bash tools/land_seed.sh RUN_SEED_DIR LABEL [--no-eval | --candidate]
#   e.g. bash tools/land_seed.sh runs/campaign/tower_scratch_ppo/ppo/TowerCrane-v1/seed0 ppo-offset
#
# --candidate: a candidate entry the val rule has not chosen (results/campaign/PLAN.md, "Protocol"): its
# weights go to the record folder (results/campaign/<entry>/seed<N>/weights/), not to results/models/,
# so that tools/evaluate_all.sh does not open test for it; nothing is evaluated.
#
# RUN_SEED_DIR is a sweep job's folder (it holds done.json once training and its export finished);
# LABEL is the entry's name on the leaderboard. The crane and the entry folder are read from the
# path (<out>/<algo>/<Env>-v1/seed<N>). Refuses an unfinished seed, one whose weights are missing, or a
# val row without its CSV.
set -euo pipefail
run="${1:?RUN_SEED_DIR}"; label="${2:?LABEL}"; eval="${3:-}"
seed="$(basename "$run")"
env_name="$(basename "$(dirname "$run")")"
algo="$(basename "$(dirname "$(dirname "$run")")")"
out="$(dirname "$(dirname "$(dirname "$run")")")"  # the sweep's out folder, named after its entry
entry="$(basename "$out")"
case "$env_name" in
  TowerCrane-*) crane=tower ;;
  ShipCrane-*) crane=ship ;;
  *) echo "land_seed: cannot tell the crane from $env_name" >&2; exit 2 ;;
esac
[[ -f "$run/done.json" ]] || { echo "land_seed: $run is not finished (no done.json)" >&2; exit 2; }
[[ -f "$run/weights/model.json" ]] || { echo "land_seed: $run has no weights/model.json" >&2; exit 2; }
# the sweep's val rows of this seed (<out>/eval/<suite>/<algo>-seed<N>.json and its CSV), which its rule reads
rows=()
for row in "$out"/eval/*/"$algo-$seed".json; do
  [[ -f "$row" ]] || continue
  [[ -f "${row%.json}.csv" ]] || { echo "land_seed: $row has no CSV beside it" >&2; exit 2; }
  rows+=("$row" "${row%.json}.csv")
done
record="results/campaign/$entry/$seed"
case "$eval" in
  --candidate) models="$record/weights" ;;
  --no-eval | "") models="results/models/$label/$crane/$seed" ;;
  *) echo "land_seed: unknown option $eval (--no-eval or --candidate)" >&2; exit 2 ;;
esac
mkdir -p "$models" "$record"
cp "$run"/weights/* "$models/"
cp "$run/scores.csv" "$run/config.yaml" "$record/"
cp "$run/best/selection.json" "$record/"
if ((${#rows[@]})); then cp "${rows[@]}" "$record/"; fi
echo "landed $run -> $models, $record"
if [[ -z "$eval" ]]; then
  for split in test ood robust; do
    crane-rl evaluate "$models" --suite "${crane}_v1_${split}" --workers 1 --out results/v1/eval --no-progress --force
  done
fi
