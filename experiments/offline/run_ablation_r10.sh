#!/bin/sh
# Issue 16, ablation row at the recipe's final size (round 10 of results.md): the recipe without
# its coherence stage, i.e. the hidden-128 4-layer encoder from random weights with the recipe's
# vocabulary, fine-tuned as the recipe fine-tunes (configs/offline/finetune.json, 30 epochs, one
# thread per seed, the three seeds side by side), then scored on the test split once, alone and
# with the rule checker first (templates; templates and free text), as score_test.sh scores the
# recipe's rows. Round 1 measured this ablation at hidden 64 only; nothing is chosen on it.
#   cohex recipe configs/offline/recipe.json      # its vocab stage at least (runs/recipe/vocab)
#   sh experiments/offline/run_ablation_r10.sh
# `novel` is relative to train.csv and the recipe's generated pairs, the same subset as every
# other row of results.md.
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
R=$E/runs/recipe
SEEDS=${SEEDS:-"0 1 2"}
[ -f "$R/vocab/config.json" ] && [ -f "$R/finetune/data/generated.json" ] || {
  echo "run cohex recipe configs/offline/recipe.json first (its data and vocab stages)" >&2
  exit 2
}
pids=""
for seed in $SEEDS; do
  out="$E/runs/r10-scratch-h128-ft30-s$seed"
  [ -f "$out/metrics.json" ] || "$COHEX" -q train --config configs/offline/finetune.json \
    --resume --set "model.init=$R/vocab/config.json" --set "train.epochs=30" \
    --set "train.seed=$seed" --set "output_dir=$out" &
  pids="$pids $!"
done
for pid in $pids; do wait "$pid"; done
# Validation (for summarize.py's column) and test, each: the model, then its predictions with the
# rule checker first.
for seed in $SEEDS; do
  run="$E/runs/r10-scratch-h128-ft30-s$seed"
  train="--train coexp:preprocessed/train.csv --train $R/finetune/data/generated.json"
  for split in val test; do
    [ -f "$run/$split/report.json" ] || "$COHEX" -q eval --data "coexp:preprocessed/$split.csv" \
      --model "$run/best" --max-length 256 --name scratch-h128-ft30 --out "$run/$split" \
      $train > /dev/null
    [ -f "$run/$split-hybrid/report.json" ] || "$COHEX" -q eval \
      --data "coexp:preprocessed/$split.csv" --predictions "$run/$split/predictions.jsonl" \
      --rules-first --name scratch-h128-ft30-rules --out "$run/$split-hybrid" $train > /dev/null
    [ -f "$run/$split-hybrid-free-text/report.json" ] || "$COHEX" -q eval \
      --data "coexp:preprocessed/$split.csv" --predictions "$run/$split/predictions.jsonl" \
      --rules-first --rules-free-text --name scratch-h128-ft30-rules-free-text \
      --out "$run/$split-hybrid-free-text" $train > /dev/null
  done
done
# The table: /usr/bin/python3 experiments/offline/summarize.py (rows scratch-h128-ft30*)
