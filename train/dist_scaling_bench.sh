#!/bin/sh
# The data-parallel scaling figure: DeBERTa-v3-xsmall's shape (hidden 384, 12 layers, 6 heads, its
# 128,100-piece embedding) from random weights, global batch 16 x 128 tokens, 15 optimiser steps
# on train.csv's first 240 pairs, on this machine: one process with 2 threads against two ranks
# (`cohex launch`) with 1 thread each and batch 8. Prints the median examples/s and, for the two
# ranks, the median seconds per step spent in the gradient all-reduce (train_log's allreduce_s).
#   sh train/dist_scaling_bench.sh [OUT_DIR]
set -eu
COHEX=${COHEX:-build/cohex}
OUT=${1:-/tmp/cohex-dist-bench}
rm -rf "$OUT" && mkdir -p "$OUT"
COEXP=${COHEX_COEXP_DIR:-../shared/coexp}
head -241 "$COEXP/preprocessed/train.csv" > "$OUT/train.tsv"
head -17 "$COEXP/preprocessed/val.csv" > "$OUT/val.tsv"
cat > "$OUT/xsmall.json" <<JSON
{"model_type": "deberta-v2", "vocab_size": 128100, "hidden_size": 384, "num_hidden_layers": 12,
 "num_attention_heads": 6, "intermediate_size": 1536, "hidden_act": "gelu",
 "hidden_dropout_prob": 0.1, "attention_probs_dropout_prob": 0.1,
 "max_position_embeddings": 512, "type_vocab_size": 0, "initializer_range": 0.02,
 "layer_norm_eps": 1e-7, "relative_attention": true, "max_relative_positions": -1,
 "position_buckets": 256, "norm_rel_ebd": "layer_norm", "share_att_key": true,
 "pos_att_type": ["p2c", "c2p"], "position_biased_input": false, "pad_token_id": 0,
 "pooler_hidden_size": 384, "pooler_dropout": 0.0, "pooler_hidden_act": "gelu"}
JSON
# A 1000-piece vocabulary of the pairs; the model keeps xsmall's 128,100-row embedding (ids
# past the vocabulary are never looked up, but their rows are trained and all-reduced).
"$COHEX" -q vocab --input "$OUT/train.tsv" --vocab-size 1000 --architecture "$OUT/xsmall.json" \
  --out "$OUT/vocab" > /dev/null
/usr/bin/python3 -c "import json,sys; p=sys.argv[1]; c=json.load(open(p)); c['vocab_size']=128100; json.dump(c,open(p,'w'))" "$OUT/vocab/config.json"
config() {  # NAME BATCH THREADS
  cat > "$OUT/$1.json" <<JSON
{"model": {"init": "$OUT/vocab/config.json", "max_length": 128},
 "data": {"train": "$OUT/train.tsv", "val": "$OUT/val.tsv"},
 "train": {"epochs": 1, "batch_size": $2, "learning_rate": 1e-4, "threads": $3,
           "eval_every": 1000, "seed": 0},
 "output_dir": "$OUT/$1"}
JSON
}
config one 16 2
config two 8 1
"$COHEX" -q train --config "$OUT/one.json" > /dev/null
"$COHEX" -q launch --nproc 2 -- -q train --config "$OUT/two.json" > /dev/null
/usr/bin/python3 - "$OUT" <<'PY'
import json, statistics, sys
out = sys.argv[1]
for name, label in (("one", "1 process x 2 threads, batch 16"),
                    ("two", "2 ranks x 1 thread, batch 8 each")):
    lines = [json.loads(l) for l in open(f"{out}/{name}/train_log.jsonl") if '"eval"' not in l]
    lines = lines[1:]  # the first step warms up
    ex = statistics.median(l["examples_per_s"] for l in lines)
    red = [l["allreduce_s"] for l in lines if "allreduce_s" in l]
    step = statistics.median(16 / l["examples_per_s"] for l in lines)
    extra = f", all-reduce {statistics.median(red):.3f} s of {step:.3f} s/step" if red else ""
    print(f"{label}: {ex:.1f} examples/s ({ex * 128:.0f} tokens/s at 128){extra}")
PY
