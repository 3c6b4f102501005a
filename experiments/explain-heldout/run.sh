#!/bin/sh
# The explanations experiment: `cohex explain --all` over 500 generated episodes of three
# held-out task types (configs/datagen/heldout-quickstart.json: make salad, warm water, store
# egg), with two models of three training seeds each, each with and without the rule checker
# first: the quickstart's generated-data model, and the offline recipe's fine-tuned model
# (configs/offline/recipe.json, whose generated data and the paper's split both hold these task
# types out). From the repository root: sh experiments/explain-heldout/run.sh
# The recipe takes about 1.5 hours of 2 cores; an existing run in its output folder is reused.
set -eu
here=experiments/explain-heldout
runs=$here/runs
mkdir -p "$runs"
build/cohex -q datagen --config configs/datagen/heldout-quickstart.json --episodes \
  --out "$runs/episodes.json"
for seed in 0 1 2; do
  [ -f "$runs/quickstart-$seed/generated/train/best/config.json" ] ||
    build/cohex quickstart --config "$here/quickstart-seed$seed.json" --no-paper-split \
      --out "$runs/quickstart-$seed" --force > "$runs/quickstart-$seed.log" 2>&1
done
for seed in 0 1 2; do
  model=$runs/quickstart-$seed/generated/train/best
  build/cohex explain --all --episode "$runs/episodes.json" --model "$model" \
    --out "$runs/explain-$seed-model" --force > "$runs/explain-$seed-model.txt"
  build/cohex explain --all --rules-first --episode "$runs/episodes.json" --model "$model" \
    --out "$runs/explain-$seed-rules" --force > "$runs/explain-$seed-rules.txt"
done
recipe=experiments/offline/runs/recipe
recipe_model() { echo "$recipe/finetune/runs/offline-recipe/seed-$1/train/best"; }
[ -f "$(recipe_model 2)/config.json" ] ||
  build/cohex recipe configs/offline/recipe.json > "$runs/recipe.log" 2>&1
for seed in 0 1 2; do
  model=$(recipe_model $seed)
  build/cohex explain --all --episode "$runs/episodes.json" --model "$model" \
    --out "$runs/explain-recipe-$seed-model" --force > "$runs/explain-recipe-$seed-model.txt"
  build/cohex explain --all --rules-first --episode "$runs/episodes.json" --model "$model" \
    --out "$runs/explain-recipe-$seed-rules" --force > "$runs/explain-recipe-$seed-rules.txt"
done
python3 "$here/summarize.py" "$runs" > "$here/results-table.md"
