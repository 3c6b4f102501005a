#!/bin/sh
# The offline recipe's ablation rows at the recipe's final size (round 10 of results.md). The recipe is the
# hidden-128 4-layer encoder, its coherence stage, then the paper's fine-tuning for 30 epochs;
# these rows change the start of the fine-tuning:
#   scratch  the encoder from random weights with the recipe's vocabulary (no coherence stage)
#   mlm      MLM pre-training only (configs/offline/pretrain-mlm-h128.json: round 1's MLM
#            settings with the recipe's vocabulary and generated corpus), no coherence stage
#   rtd      RTD pre-training only (configs/offline/pretrain-rtd-h128.json: round 1's RTD
#            settings, the same vocabulary and corpus), no coherence stage (round 13)
#   coh-mlm  MLM pre-training, then the coherence stage: round 11's candidate, whose fine-tuned
#            runs run_selection_mlm_then_coherence.sh made (experiments/offline/runs/r11-coh-mlm-h128/ft30-s*);
#            not chosen on validation, scored here as the issue's "pre-training + coherence
#            stage" row (round 13)
# Each is fine-tuned as the recipe fine-tunes (configs/offline/finetune.json, 30 epochs, one thread
# per seed, the three seeds side by side), then scored on validation and on the test split once,
# alone and with the rule checker first (templates; templates and free text), as score_test.sh
# scores the recipe's rows. Round 1 measured these ablations at hidden 64 only; nothing is chosen
# on them.
#   cohex recipe configs/offline/recipe.json      # its data and vocab stages at least
#   ROWS="scratch mlm" sh experiments/offline/run_ablation_finetune_start.sh
#   ROWS="rtd coh-mlm" sh experiments/offline/run_ablation_finetune_start.sh      # round 13
# `novel` is relative to train.csv and the recipe's generated pairs, the same subset as every
# other row of results.md. The table: /usr/bin/python3 experiments/offline/summarize.py
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
R=$E/runs/recipe
SEEDS=${SEEDS:-"0 1 2"}
ROWS=${ROWS:-"scratch"}
. "$E/finetune_seeds.sh"
[ -f "$R/vocab/config.json" ] && [ -f "$R/finetune/data/generated.json" ] || {
  echo "run cohex recipe configs/offline/recipe.json first (its data and vocab stages)" >&2
  exit 2
}
for row in $ROWS; do
  name="$row-h128-ft30"
  prefix="$E/runs/r10-$name-s"
  case $row in
    scratch) init="$R/vocab/config.json" ;;
    mlm | rtd)
      [ "$row" = mlm ] && init="$E/runs/r10-pretrain-mlm-h128/final"
      [ "$row" = rtd ] && init="$E/runs/r13-pretrain-rtd-h128/final"
      [ -f "$init/config.json" ] || "$COHEX" pretrain \
        --config "configs/offline/pretrain-$row-h128.json" --resume
      ;;
    coh-mlm)
      init="$E/runs/r11-coh-mlm-h128/coherence/best"
      prefix="$E/runs/r11-coh-mlm-h128/ft30-s"
      [ -f "$init/config.json" ] || {
        echo "run experiments/offline/run_selection_mlm_then_coherence.sh first" >&2; exit 2; }
      ;;
    *) echo "unknown row $row (scratch, mlm, rtd, coh-mlm)" >&2; exit 2 ;;
  esac
  finetune_seeds "$init" "$prefix"
  # Validation (for summarize.py's column) and test, each: the model, then its predictions with
  # the rule checker first.
  for seed in $SEEDS; do
    run="$prefix$seed"
    train="--train coexp:preprocessed/train.csv --train $R/finetune/data/generated.json"
    for split in val test; do
      [ -f "$run/$split/report.json" ] || "$COHEX" -q eval \
        --data "coexp:preprocessed/$split.csv" --model "$run/best" --max-length 256 \
        --name "$name" --out "$run/$split" $train > /dev/null
      [ -f "$run/$split-hybrid/report.json" ] || "$COHEX" -q eval \
        --data "coexp:preprocessed/$split.csv" --predictions "$run/$split/predictions.jsonl" \
        --rules-first --name "$name-rules" --out "$run/$split-hybrid" $train > /dev/null
      [ -f "$run/$split-hybrid-free-text/report.json" ] || "$COHEX" -q eval \
        --data "coexp:preprocessed/$split.csv" --predictions "$run/$split/predictions.jsonl" \
        --rules-first --rules-free-text --name "$name-rules-free-text" \
        --out "$run/$split-hybrid-free-text" $train > /dev/null
    done
  done
done
