#!/bin/sh
# The offline recipe, selection round 6: the rule checker's free-text reader
# (`cohex eval --rules-first --rules-free-text`, rules/free_text_reader.h) on the RoboFail
# pairs, round 4's models for what it does not read. Nothing is trained for the row itself: each
# of round 4's seeds is scored on validation with it. Validation cannot choose it (its 11
# RoboFail pairs: 10 share their record with train.csv, so the model has seen their text), so
# the choice is made on a grouped cross-validation of train.csv's RoboFail pairs by task type
# (folds/run_folds.sh, which fine-tunes one model per fold). Runs round 4 first when its models
# are not there:
#   sh experiments/offline/run_selection_free_text.sh
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
R=$E/runs/r2-h128
SEEDS=${SEEDS:-"0 1 2"}
SEEDS="$SEEDS" COHEX="$COHEX" sh "$E/run_selection_rules_first.sh"
for seed in $SEEDS; do
  run="$R/ft30-coh-scratch-s$seed"
  [ -f "$run/val-hybrid-free-text/report.json" ] || "$COHEX" -q eval \
    --data coexp:preprocessed/val.csv --predictions "$run/val-model/predictions.jsonl" \
    --rules-first --rules-free-text --name coh-scratch-h128-ft30-rules-free-text \
    --out "$run/val-hybrid-free-text" > /dev/null
done
COHEX="$COHEX" sh "$E/folds/run_folds.sh"
# The tables: /usr/bin/python3 experiments/offline/summarize.py; folds: folds/summarize_folds.py
