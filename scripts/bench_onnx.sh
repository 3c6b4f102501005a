#!/usr/bin/env bash
# cohex's inference (cohex bench, fp32 and bf16) beside ONNX Runtime on cohex's own ONNX export
# of the same architecture, in one run on this machine: DeBERTa-v3-base-sized (768 wide, 12
# layers, 128100-row vocabulary, 256 position buckets) with random weights, batch 8 x 128
# tokens, 2 threads. Prints a Markdown table (seconds per batch, the mean of the timed runs
# after one warm-up, and the ratio to ONNX Runtime's time).
#
#   scripts/bench_onnx.sh [WORK_DIR]     # default scratch/bench-onnx; about 3 minutes
#
# The model folder is made by `cohex train` (one step on eight pairs of the authors' data,
# from the architecture config: random weights with the fresh head) and exported with
# `cohex export --format onnx`; both are kept in WORK_DIR and reused by a later run. ONNX
# Runtime is onnxruntime-node from build/node (scripts/bootstrap.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${COHEX_BUILD_DIR:-build}
work=${1:-scratch/bench-onnx}
threads=2 batch=8 seq=128 steps=3
cohex=$build/cohex
mkdir -p "$work"
work=$(cd "$work" && pwd)

if [[ ! -f $work/onnx/model.onnx ]]; then
  # microsoft/deberta-v3-base's config.json (its architecture fields).
  cat >"$work/deberta-v3-base.json" <<'JSON'
{"model_type": "deberta-v2", "vocab_size": 128100, "hidden_size": 768, "num_hidden_layers": 12,
 "num_attention_heads": 12, "intermediate_size": 3072, "hidden_act": "gelu",
 "hidden_dropout_prob": 0.1, "attention_probs_dropout_prob": 0.1,
 "max_position_embeddings": 512, "type_vocab_size": 0, "initializer_range": 0.02,
 "layer_norm_eps": 1e-7, "relative_attention": true, "max_relative_positions": -1,
 "position_buckets": 256, "norm_rel_ebd": "layer_norm", "share_att_key": true,
 "pos_att_type": ["p2c", "c2p"], "position_biased_input": false, "pad_token_id": 0,
 "pooler_hidden_size": 768, "pooler_dropout": 0, "pooler_hidden_act": "gelu"}
JSON
  head -9 ../shared/coexp/preprocessed/train.csv >"$work/pairs.tsv"
  cat >"$work/train.json" <<JSON
{"model": {"init": "$work/deberta-v3-base.json",
           "tokenizer": "$(pwd)/../shared/fixtures/hf-tiny/deberta-v3-tiny", "max_length": 128},
 "data": {"train": "$work/pairs.tsv", "val": "$work/pairs.tsv", "test": "$work/pairs.tsv"},
 "train": {"epochs": 1, "batch_size": 8}, "output_dir": "$work/run"}
JSON
  "$cohex" -q train --config "$work/train.json" --force >&2
  "$cohex" -q export --checkpoint "$work/run/best" --out "$work/onnx" --format onnx --force >&2
fi

cohex_time() {  # extra flags → seconds per inference batch
  "$cohex" -q --threads "$threads" bench --config "$work/onnx/config.json" --batch "$batch" \
    --seq "$seq" --mode infer --steps "$steps" --json "$@" 2>/dev/null |
    sed -n 's/.*"infer_batch_s":\([0-9.e-]*\).*/\1/p'
}
fp32=$(cohex_time)
bf16=$(cohex_time --bf16)
ort=$(NODE_PATH=$build/node/node_modules node -e '
const ort = require("onnxruntime-node");
const [model, threads, batch, seq, steps] = process.argv.slice(1);
(async () => {
  const s = await ort.InferenceSession.create(model,
      {intraOpNumThreads: +threads, interOpNumThreads: 1, executionMode: "sequential"});
  const n = batch * seq;
  const ids = BigInt64Array.from({length: n}, (_, i) => BigInt(1 + (i * 7919) % 128000));
  const feeds = {input_ids: new ort.Tensor("int64", ids, [+batch, +seq]),
                 attention_mask: new ort.Tensor("int64", new BigInt64Array(n).fill(1n), [+batch, +seq])};
  await s.run(feeds);  // warm-up
  const t0 = process.hrtime.bigint();
  for (let i = 0; i < steps; ++i) await s.run(feeds);
  console.log(Number(process.hrtime.bigint() - t0) / 1e9 / steps);
})();' "$work/onnx/model.onnx" "$threads" "$batch" "$seq" "$steps")

ratio() { awk -v a="$1" -v b="$ort" 'BEGIN { printf "%.2f", a / b }'; }
echo "DeBERTa-v3-base-sized, random weights, batch $batch x $seq tokens, $threads threads," \
  "mean of $steps runs after a warm-up; $(date -u +%Y-%m-%d), $(nproc) cores," \
  "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo
echo "| engine | s / batch | x ONNX Runtime |"
echo "|---|---|---|"
printf '| cohex fp32 | %.3f | %s |\n' "$fp32" "$(ratio "$fp32")"
printf '| cohex bf16 | %.3f | %s |\n' "$bf16" "$(ratio "$bf16")"
printf '| ONNX Runtime 1.30 fp32 (cohex export) | %.3f | 1.00 |\n' "$ort"
