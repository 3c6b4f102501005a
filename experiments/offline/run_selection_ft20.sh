#!/bin/sh
# The offline recipe, selection round 3: round 2's encoder and coherence stage
# (run_selection_h128.sh), fine-tuned for 20 epochs instead of 10 (two of round 2's three seeds had
# their best validation score at the last step). Validation split only; one thread:
#   sh experiments/offline/run_selection_ft20.sh
# EPOCHS=N fine-tunes for N epochs into ft<N>-coh-scratch-s<seed> (round 4: run_selection_ft30.sh).
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
C=configs/offline
R=$E/runs/r2-h128
SEEDS=${SEEDS:-"0 1 2"}
EPOCHS=${EPOCHS:-20}
[ -f "$R/coherence-scratch/best/config.json" ] || {
  echo "run experiments/offline/run_selection_h128.sh first" >&2; exit 2; }
for seed in $SEEDS; do
  out="$R/ft$EPOCHS-coh-scratch-s$seed"
  start=$(date +%s)
  [ -f "$out/metrics.json" ] || { "$COHEX" -q train --config "$C/finetune.json" --resume \
    --set "model.init=$R/coherence-scratch/best" --set "train.epochs=$EPOCHS" \
    --set "train.seed=$seed" --set "output_dir=$out";
    echo "ft$EPOCHS-coh-scratch-s$seed $(( $(date +%s) - start ))" >> "$R/timings.txt"; }
done
# The validation table: /usr/bin/python3 experiments/offline/summarize.py
