#!/bin/sh
# The offline recipe, selection round 5: rules first, round 4's model for the rest (the
# hybrid of `cohex eval --rules-first`): the rule checker labels the pairs whose text it reads
# (the templated counterfactual pairs), round 4's fine-tuned models the others (RoboFail's free
# text). Nothing is trained; each of round 4's seeds is scored on the validation split with and
# without the rule checker (the same model, the same truncation), so the two rows compare like
# for like. Runs round 4 first when its models are not there:
#   sh experiments/offline/run_selection_rules_first.sh
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
R=$E/runs/r2-h128
SEEDS=${SEEDS:-"0 1 2"}
for seed in $SEEDS; do
  [ -f "$R/ft30-coh-scratch-s$seed/metrics.json" ] || SEEDS=$seed COHEX="$COHEX" \
    sh "$E/run_selection_ft30.sh"
done
for seed in $SEEDS; do
  run="$R/ft30-coh-scratch-s$seed"
  [ -f "$run/val-model/report.json" ] || "$COHEX" -q eval --data coexp:preprocessed/val.csv \
    --model "$run/best" --max-length 256 --name coh-scratch-h128-ft30 --out "$run/val-model" \
    > /dev/null
  [ -f "$run/val-hybrid/report.json" ] || "$COHEX" -q eval --data coexp:preprocessed/val.csv \
    --predictions "$run/val-model/predictions.jsonl" --rules-first \
    --name coh-scratch-h128-ft30-rules --out "$run/val-hybrid" > /dev/null
done
# The validation table: /usr/bin/python3 experiments/offline/summarize.py
