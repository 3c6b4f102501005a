#!/bin/sh
# The offline recipe: scores the paper's test split ONCE for each reported row (run after
# run_selection.sh for round 1 and run_selection_{h128,ft20,ft30,rules_first,free_text}.sh for
# rounds 2 to 6; every choice was made on validation before). A row whose report exists is not scored again.
# `novel` is relative to the union of every row's training data (train.csv and the generated
# pairs of the coherence stage and the pre-training corpus), the same subset for every row.
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
SEEDS=${SEEDS:-"0 1 2"}
# ROW:RUN-PREFIX, the runs being $E/runs/RUN-PREFIX-s<seed>.
for spec in scratch:ft-scratch mlm:ft-mlm rtd:ft-rtd coh-scratch:ft-coh-scratch \
            coh-mlm:ft-coh-mlm coh-scratch-h128:r2-h128/ft-coh-scratch \
            coh-scratch-h128-ft20:r2-h128/ft20-coh-scratch \
            coh-scratch-h128-ft30:r2-h128/ft30-coh-scratch; do
  row=${spec%%:*}
  for seed in $SEEDS; do
    run="$E/runs/${spec#*:}-s$seed"
    [ -d "$run/best" ] || continue  # a round not run here
    [ -f "$run/test/report.json" ] || "$COHEX" -q eval --data coexp:preprocessed/test.csv \
      --model "$run/best" --max-length 256 --name "$row" --out "$run/test" \
      --train coexp:preprocessed/train.csv --train "$E/data/generated.json" > /dev/null
  done
done
# Round 5 (run_selection_rules_first.sh): round 4's test predictions with the rule checker first.
for seed in $SEEDS; do
  run="$E/runs/r2-h128/ft30-coh-scratch-s$seed"
  [ -f "$run/test/predictions.jsonl" ] || continue
  [ -f "$run/test-hybrid/report.json" ] || "$COHEX" -q eval --data coexp:preprocessed/test.csv \
    --predictions "$run/test/predictions.jsonl" --rules-first --name coh-scratch-h128-ft30-rules \
    --out "$run/test-hybrid" \
    --train coexp:preprocessed/train.csv --train "$E/data/generated.json" > /dev/null
done
# Round 6 (run_selection_free_text.sh): round 4's test predictions with the rule checker first, its
# free-text reader included (chosen on the grouped cross-validation of folds/run_folds.sh).
for seed in $SEEDS; do
  run="$E/runs/r2-h128/ft30-coh-scratch-s$seed"
  [ -f "$run/test/predictions.jsonl" ] || continue
  [ -f "$run/test-hybrid-free-text/report.json" ] || "$COHEX" -q eval \
    --data coexp:preprocessed/test.csv --predictions "$run/test/predictions.jsonl" \
    --rules-first --rules-free-text --name coh-scratch-h128-ft30-rules-free-text \
    --out "$run/test-hybrid-free-text" \
    --train coexp:preprocessed/train.csv --train "$E/data/generated.json" > /dev/null
done
