#!/bin/sh
# The offline recipe, selection round 11 (results.md; rule written before any score): MLM
# pre-training *then* the coherence stage at the recipe's size, i.e. the recipe with its coherence
# stage started from round 10's MLM encoder (configs/offline/pretrain-mlm-h128.json) instead of
# random weights; then the recipe's fine-tuning (30 epochs, three seeds side by side). Validation
# only: this script never reads the test split (it is scored once, afterwards, only if the rule
# chooses the candidate).
#   cohex recipe configs/offline/recipe.json     # its data and vocab stages at least
#   ROWS=mlm sh experiments/offline/run_ablation_finetune_start.sh   # the MLM encoder (or its pretrain step)
#   sh experiments/offline/run_selection_mlm_then_coherence.sh
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
R=$E/runs/recipe
MLM=$E/runs/r10-pretrain-mlm-h128/final
OUT=$E/runs/r11-coh-mlm-h128
SEEDS=${SEEDS:-"0 1 2"}
. "$E/finetune_seeds.sh"
[ -f "$MLM/config.json" ] && [ -f "$R/finetune/data/generated.json" ] || {
  echo "run cohex recipe configs/offline/recipe.json and ROWS=mlm run_ablation_finetune_start.sh first" >&2
  exit 2
}
# The coherence stage as the recipe runs it (one thread), from the MLM encoder.
[ -f "$OUT/coherence/metrics.json" ] || "$COHEX" train --config configs/offline/coherence.json \
  --resume --set "model.init=$MLM" --set "data.train=$R/finetune/data/generated.json" \
  --set "train.threads=1" --set "output_dir=$OUT/coherence"
finetune_seeds "$OUT/coherence/best" "$OUT/ft30-s"
# The rule's numbers: each seed's best validation macro-F1 (metrics.json), mean ± sd.
python3 - "$OUT" $SEEDS <<'EOF'
import json, statistics, sys
out, seeds = sys.argv[1], sys.argv[2:]
vals = [json.load(open(f"{out}/ft30-s{s}/metrics.json"))["best"]["val"]["macro_f1"] for s in seeds]
print("validation macro-F1 per seed: " + " / ".join(f"{v:.4f}" for v in vals))
print(f"mean {statistics.mean(vals):.3f} ± {statistics.stdev(vals) if len(vals) > 1 else 0:.3f}")
EOF
