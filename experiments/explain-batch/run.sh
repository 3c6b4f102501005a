#!/bin/sh
# cohex explain over the 50-episode set (25 episodes each of configs/datagen/paper-cf.json
# and configs/datagen/all-tasks.json, fixed seeds) with the quickstart's generated-data model, and
# the outcome counts of each batch's summary.json. Run after `build/cohex quickstart` (its default
# output folder, experiments/quickstart/):
#   sh experiments/explain-batch/run.sh
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/explain-batch
MODEL=${MODEL:-experiments/quickstart/generated/train/best}
[ -f "$MODEL/config.json" ] || { echo "no model in $MODEL: run build/cohex quickstart first" >&2; exit 2; }
mkdir -p "$E/data" "$E/runs"
for config in paper-cf all-tasks; do
  episodes="$E/data/$config-episodes.json"
  [ -f "$episodes" ] || "$COHEX" -q datagen --config "configs/datagen/$config.json" --episodes \
    --count 25 --seed 23 --out "$episodes"
  "$COHEX" -q explain --all --episode "$episodes" --model "$MODEL" --out "$E/runs/$config" --force
done
/usr/bin/python3 - "$E/runs" <<'PY'
import json, pathlib, sys
runs = pathlib.Path(sys.argv[1])
for config in ["paper-cf", "all-tasks"]:
    s = json.load(open(runs / config / "summary.json"))
    print(config, json.dumps({k: v for k, v in s.items() if not isinstance(v, list)}))
PY
