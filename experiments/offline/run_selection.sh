#!/bin/sh
# The offline recipe, selection round 1: every stage scored on the validation split only
# (no test scoring: the configs have no data.test). Run from the repository root:
#   sh experiments/offline/run_selection.sh
# Stages skip themselves when their output exists, so the script can be re-run after a stop.
# Two fine-tunes run side by side (threads 1 each) on a 2-core machine.
set -eu
COHEX=${COHEX:-build/cohex}
E=experiments/offline
C=configs/offline
SEEDS=${SEEDS:-"0 1 2"}
mkdir -p "$E/data" "$E/runs"

stamp() { date -u +%H:%M:%S; }
timed() {  # timed NAME COMMAND...: runs and appends "NAME seconds" to runs/timings.txt
  name=$1; shift
  start=$(date +%s)
  "$@"
  echo "$name $(( $(date +%s) - start ))" >> "$E/runs/timings.txt"
}

# 1. Generated, rule-labelled coherence pairs: the ten task types minus the paper's unseen three,
#    plus the 23 extended ones (the generator at the fidelity the generator-fidelity study chose on validation).
[ -f "$E/data/generated.json" ] || timed datagen "$COHEX" -q datagen \
  --config configs/ablations/generator-fidelity/seen-plus-new-authors-80.json \
  --count 20000 --seed 101 --out "$E/data/generated.json"

# 2. A DeBERTa-v3-style vocabulary (1000 pieces, as the from-scratch recipe) from the corpus.
[ -d "$E/runs/vocab" ] || timed vocab "$COHEX" -q vocab --input coexp:preprocessed/train.csv \
  --input "$E/data/generated.json" --vocab-size 1000 \
  --architecture configs/models/deberta-v3-quickstart.json --out "$E/runs/vocab"

# 3. Pre-training (MLM, RTD).
for objective in mlm rtd; do
  [ -f "$E/runs/pretrain-$objective/final/config.json" ] || timed "pretrain-$objective" \
    "$COHEX" pretrain --config "$C/pretrain-$objective.json" --resume
done

# 4. The coherence stage (generated pairs, validated on the split's val) from scratch and from
#    the MLM encoder.
coherence() {  # coherence NAME INIT
  [ -f "$E/runs/coherence-$1/final/config.json" ] || timed "coherence-$1" \
    "$COHEX" train --config "$C/coherence.json" --resume \
    --set "model.init=$2" --set "output_dir=$E/runs/coherence-$1"
}
coherence scratch "$E/runs/vocab/config.json"
coherence mlm "$E/runs/pretrain-mlm/final"

# 5. The paper's fine-tuning (from-scratch adaptation: 10 epochs, lr 5e-4, 100 warm-up steps)
#    from each starting point, three seeds, two at a time.
finetune() {  # finetune NAME INIT SEED
  out="$E/runs/ft-$1-s$3"
  [ -f "$out/metrics.json" ] || timed "ft-$1-s$3" "$COHEX" -q train \
    --config "$C/finetune.json" --resume --set "model.init=$2" --set "train.seed=$3" \
    --set "output_dir=$out"
}
for init in "scratch $E/runs/vocab/config.json" "mlm $E/runs/pretrain-mlm/final" \
            "rtd $E/runs/pretrain-rtd/final" "coh-scratch $E/runs/coherence-scratch/best" \
            "coh-mlm $E/runs/coherence-mlm/best"; do
  set -- $init
  pids=""
  for seed in $SEEDS; do
    finetune "$1" "$2" "$seed" &
    pids="$pids $!"
    if [ "$(echo $pids | wc -w)" -ge 2 ]; then wait $pids; pids=""; fi
  done
  [ -z "$pids" ] || wait $pids
done

# 6. The validation table (best validation macro-F1 of each run; mean ± sd over seeds).
/usr/bin/python3 - "$E/runs" <<'PY'
import json, statistics, sys, pathlib
runs = pathlib.Path(sys.argv[1])
rows = {}
for m in sorted(runs.glob("ft-*-s*/metrics.json")):
    name = m.parent.name.rsplit("-s", 1)[0][3:]
    rows.setdefault(name, []).append(json.load(open(m))["best"]["val"]["macro_f1"])
for name, v in rows.items():
    sd = statistics.stdev(v) if len(v) > 1 else 0.0
    print(f"{name:12s} val macro-F1 {statistics.mean(v):.3f} ± {sd:.3f}  ({', '.join(f'{x:.3f}' for x in v)})")
PY
