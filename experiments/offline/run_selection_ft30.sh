#!/bin/sh
# The offline recipe, selection round 4: round 3's configuration (round 2's encoder and
# coherence stage, run_selection_h128.sh) fine-tuned for 30 epochs instead of 20 (round 3's best
# validation steps were again near the end: 2432, 2432, 2304 of 2560). Validation split only; one
# thread. Re-creates what rounds 1 and 2 made when the folder is new (datagen, vocabulary,
# coherence stage: the same configs and seeds):
#   sh experiments/offline/run_selection_ft30.sh
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
mkdir -p "$E/data"
[ -f "$E/data/generated.json" ] || "$COHEX" -q datagen \
  --config configs/ablations/generator-fidelity/seen-plus-new-authors-80.json \
  --count 20000 --seed 101 --out "$E/data/generated.json"
[ -f "$E/runs/r2-h128/coherence-scratch/best/config.json" ] || SEEDS="" COHEX="$COHEX" \
  sh "$E/run_selection_h128.sh"
EPOCHS=30 COHEX="$COHEX" sh "$E/run_selection_ft20.sh"
