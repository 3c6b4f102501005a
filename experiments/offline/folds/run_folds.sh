#!/bin/sh
# The offline recipe's selection round 6: does the rule checker's free-text reader (`--rules-free-text`)
# beat the model on RoboFail pairs of task types the model was not fine-tuned on? Validation
# cannot tell (its 11 RoboFail pairs: 10 share their record with train.csv). Three folds of
# train.csv's RoboFail pairs grouped by task type (make_folds.py); for each, round 3's model
# (h128 encoder, coherence stage, 20 epochs) is fine-tuned on train.csv without the fold's
# RoboFail pairs and scored on them with and without the checker. One seed, one thread each;
# folds run side by side:
#   sh experiments/offline/folds/run_folds.sh
#
# Round 7 (RF_COPIES=3): the same, with each remaining RoboFail pair three times in the
# fine-tuning data. COHERENCE names the coherence checkpoint (round 2's, which the offline
# recipe's coherence stage reproduces bit for bit: runs/recipe/coherence/best).
#
# Round 8: COHERENCE=experiments/offline/runs/recipe-authors-00/coherence/best TAG=ft20-authors-00
#
# SEEDS (default "0"): fine-tuning seeds, e.g. SEEDS="0 1 2" — one seed per fold is too noisy to
# choose on (round 8: the spread between folds was as large as the effect). Seed 0's runs keep
# the folder names of rounds 6-8 (<tag>-minus-<fold>); seed K's are <tag>-minus-<fold>-seedK.
# The three folds of a seed train side by side, one seed after another.
#
# A measurement, nothing chosen: GROUPING=explanation holds out a third of train.csv's
# distinct RoboFail explanations per fold (folds x, y, z; every task type in each) instead of
# task types, e.g.
#   GROUPING=explanation COHERENCE=experiments/offline/runs/recipe/coherence/best \
#     SEEDS="0 1 2" sh experiments/offline/folds/run_folds.sh
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
R=$E/runs/folds
EPOCHS=${EPOCHS:-20}
RF_COPIES=${RF_COPIES:-1}
COHERENCE=${COHERENCE:-$E/runs/r2-h128/coherence-scratch/best}
[ -f "$COHERENCE/config.json" ] || {
  echo "run experiments/offline/run_selection_h128.sh first (or set COHERENCE)" >&2; exit 2; }
GROUPING=${GROUPING:-task}
FOLDS="a b c"
[ "$GROUPING" = explanation ] && FOLDS="x y z"
python3 "$E/folds/make_folds.py" "${COHEX_COEXP_DIR:-../shared/coexp}/preprocessed" "$R/data" \
  "$RF_COPIES" "$GROUPING"
tag=ft$EPOCHS
data_suffix=""
if [ "$RF_COPIES" -gt 1 ]; then
  tag=ft$EPOCHS-rf$RF_COPIES
  data_suffix=-rf$RF_COPIES
fi
# TAG names the runs of another coherence checkpoint (round 8: TAG=ft20-authors-00).
tag=${TAG:-$tag}
SEEDS=${SEEDS:-0}
for seed in $SEEDS; do
pids=""
for fold in $FOLDS; do
  (
    out="$R/$tag-minus-$fold"
    [ "$seed" = 0 ] || out="$out-seed$seed"
    [ -f "$out/metrics.json" ] || "$COHEX" -q train --config configs/offline/finetune.json \
      --resume --set "model.init=$COHERENCE" \
      --set "data.train=$R/data/train-minus-$fold$data_suffix.tsv" --set "train.epochs=$EPOCHS" \
      --set "train.seed=$seed" --set "output_dir=$out"
    [ -f "$out/fold-model/report.json" ] || "$COHEX" -q eval --data "$R/data/fold-$fold.tsv" \
      --model "$out/best" --max-length 256 --name "minus-$fold" --out "$out/fold-model" \
      > /dev/null
    for mode in rules free-text; do
      flag=""; [ "$mode" = free-text ] && flag="--rules-free-text"
      [ -f "$out/fold-$mode/report.json" ] || "$COHEX" -q eval --data "$R/data/fold-$fold.tsv" \
        --predictions "$out/fold-model/predictions.jsonl" --rules-first $flag \
        --name "minus-$fold-$mode" --out "$out/fold-$mode" > /dev/null
    done
  ) &
  pids="$pids $!"
done
failed=0
for pid in $pids; do wait "$pid" || failed=1; done
[ "$failed" = 0 ] || { echo "run_folds.sh: a fold run of seed $seed failed" >&2; exit 1; }
done
