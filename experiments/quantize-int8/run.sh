#!/bin/sh
# The accuracy cost of `--quantize int8`: Tables I-IV of trained models on the paper's test split
# (coexp:preprocessed/test.csv, 364 pairs), each model scored twice by `cohex eval --model` with
# the same flags, float32 and int8, then summarised into results.md by summarize.py.
#
# The models (trained elsewhere; nothing is trained here):
#   QUICKSTART  a `cohex quickstart` output folder: its paper-split model (default
#               experiments/quickstart; run `build/cohex quickstart` first)
#   RECIPE      a `cohex recipe configs/offline/recipe.json` output folder: the three fine-tuned
#               seeds' best checkpoints (default experiments/offline/runs/recipe)
# Usage: experiments/quantize-int8/run.sh   (COHEX, QUICKSTART, RECIPE, OUT may be set)
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/quantize-int8
OUT=${OUT:-$E/runs}
QUICKSTART=${QUICKSTART:-experiments/quickstart}
RECIPE=${RECIPE:-experiments/offline/runs/recipe}

# score NAME MODEL MAX_LENGTH RECORDED: eval in float32 and int8 into $OUT/NAME-{none,int8};
# RECORDED (the report.json of the model's own earlier eval, or "") is kept beside them for
# summarize.py's check that the float32 run reproduces it.
score() {
  [ -d "$2" ] || { echo "run.sh: $2: model folder not found (skipped)" >&2; return 0; }
  for q in none int8; do
    [ -f "$OUT/$1-$q/report.json" ] || "$COHEX" -q eval --data coexp:preprocessed/test.csv \
      --model "$2" --max-length "$3" --quantize "$q" --name "$1 ($q)" --out "$OUT/$1-$q" \
      > /dev/null
  done
  [ -z "$4" ] || [ ! -f "$4" ] || cp "$4" "$OUT/$1-none/recorded-report.json"
}

mkdir -p "$OUT"
# The quickstart's model trained on the paper's split, scored as the quickstart scores it (256).
score quickstart "$QUICKSTART/paper-split/train/best" 256 "$QUICKSTART/paper-split/eval/report.json"
# The offline recipe's model, three fine-tuning seeds, scored as the recipe scores it (256 tokens).
for seed in 0 1 2; do
  run="$RECIPE/finetune/runs/offline-recipe/seed-$seed"
  score "recipe-s$seed" "$run/train/best" 256 "$run/eval/report.json"
done
/usr/bin/python3 "$E/summarize.py" "$OUT" > "$E/results.md"
echo "wrote $E/results.md"
