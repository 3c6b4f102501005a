#!/bin/sh
# The offline recipe, selection round 2: round 1's choice (the coherence stage from random
# weights, then the paper's fine-tuning) with a larger encoder, configs/models/deberta-v3-offline-h128.json
# (hidden 128, 4 layers, 4 heads; round 1 used hidden 64, 2 layers). Validation split only.
# Runs on one thread so that the machine's other core stays free:
#   sh experiments/offline/run_selection_h128.sh
# Stages skip themselves when their output exists, so the script can be re-run after a stop.
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
C=configs/offline
R=$E/runs/r2-h128
SEEDS=${SEEDS-"0 1 2"}  # SEEDS="" runs the stages before fine-tuning only
mkdir -p "$R"
timed() {  # timed NAME COMMAND...: runs and appends "NAME seconds" to $R/timings.txt
  name=$1; shift
  start=$(date +%s)
  "$@"
  echo "$name $(( $(date +%s) - start ))" >> "$R/timings.txt"
}
# Round 1's generated pairs (run_selection.sh step 1) and its vocabulary's pieces, with the larger
# architecture.
[ -f "$E/data/generated.json" ] || { echo "run experiments/offline/run_selection.sh first" >&2; exit 2; }
[ -d "$R/vocab" ] || timed vocab "$COHEX" -q vocab --input coexp:preprocessed/train.csv \
  --input "$E/data/generated.json" --vocab-size 1000 \
  --architecture configs/models/deberta-v3-offline-h128.json --out "$R/vocab"
[ -f "$R/coherence-scratch/final/config.json" ] || timed coherence-scratch \
  "$COHEX" train --config "$C/coherence.json" --resume --set "model.init=$R/vocab/config.json" \
  --set "train.threads=1" --set "output_dir=$R/coherence-scratch"
for seed in $SEEDS; do
  out="$R/ft-coh-scratch-s$seed"
  [ -f "$out/metrics.json" ] || timed "ft-coh-scratch-s$seed" "$COHEX" -q train \
    --config "$C/finetune.json" --resume --set "model.init=$R/coherence-scratch/best" \
    --set "train.seed=$seed" --set "output_dir=$out"
done
# The validation table: /usr/bin/python3 experiments/offline/summarize.py
