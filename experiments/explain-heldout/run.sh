#!/bin/sh
# The explanations experiment: `cohex explain --all` over 500 generated episodes of the
# quickstart's three held-out task types (configs/datagen/heldout-quickstart.json), with the
# quickstart's generated-data model of three training seeds, each with and without the rule
# checker first. From the repository root: sh experiments/explain-heldout/run.sh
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
python3 "$here/summarize.py" "$runs" > "$here/results-table.md"
