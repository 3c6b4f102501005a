#!/usr/bin/env bash
# cohex's inference (cohex bench: fp32, bf16 and --quantize int8) beside ONNX Runtime on cohex's
# own ONNX export of the same architecture and the Hugging Face reference on PyTorch
# (scripts/hf_reference.py, Transformers 4.27's DeBERTa-v2 restated; HF=0 or no python3-torch
# leaves it out), in one run on this machine: DeBERTa-v3-base-sized (768 wide, 12 layers,
# 128100-row vocabulary, 256 position buckets) with random weights, batch 8 x 128 tokens, 2
# threads. The engines are timed in turn, ROUNDS times over (default 3), so that a change of the
# machine's load falls on all of them alike; each time is over STEPS runs after one warm-up
# (cohex bench's and the reference's median of them, ONNX Runtime's mean). Prints a Markdown
# table: the median over rounds of seconds per batch, and the medians over rounds of each
# round's ratios to ONNX Runtime's and to cohex fp32's time (a ratio within one round is what a
# load that changes between rounds spares).
#
#   ARCH=configs/models/deberta-v3-offline-h128.json scripts/bench_onnx.sh scratch/bench-h128
#                                        # another architecture config instead (vocab_size
#                                        # 1000, the offline recipe's, where it has none; no
#                                        # Hugging Face column)
#   scripts/bench_onnx.sh [WORK_DIR]     # default scratch/bench-onnx; about 4 minutes a round
#
# The model folder is made by `cohex train` (one step on eight pairs of the authors' data,
# from the architecture config: random weights with the fresh head) and exported with
# `cohex export --format onnx`; both are kept in WORK_DIR and reused by a later run. ONNX
# Runtime is onnxruntime-node from build/node (scripts/bootstrap.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${COHEX_BUILD_DIR:-build}
work=${1:-scratch/bench-onnx}
threads=2 batch=8 seq=128 steps=${STEPS:-3} rounds=${ROUNDS:-3}
cohex=$build/cohex
mkdir -p "$work"
work=$(cd "$work" && pwd)

if [[ ! -f $work/onnx/model.onnx ]]; then
  # microsoft/deberta-v3-base's config.json (its architecture fields), or $ARCH's.
  cat >"$work/architecture.json" <<'JSON'
{"model_type": "deberta-v2", "vocab_size": 128100, "hidden_size": 768, "num_hidden_layers": 12,
 "num_attention_heads": 12, "intermediate_size": 3072, "hidden_act": "gelu",
 "hidden_dropout_prob": 0.1, "attention_probs_dropout_prob": 0.1,
 "max_position_embeddings": 512, "type_vocab_size": 0, "initializer_range": 0.02,
 "layer_norm_eps": 1e-7, "relative_attention": true, "max_relative_positions": -1,
 "position_buckets": 256, "norm_rel_ebd": "layer_norm", "share_att_key": true,
 "pos_att_type": ["p2c", "c2p"], "position_biased_input": false, "pad_token_id": 0,
 "pooler_hidden_size": 768, "pooler_dropout": 0, "pooler_hidden_act": "gelu"}
JSON
  if [[ -n ${ARCH:-} ]]; then
    /usr/bin/python3 -c 'import json, sys; c = json.load(open(sys.argv[1]))
c.setdefault("vocab_size", 1000); json.dump(c, open(sys.argv[2], "w"))' "$ARCH" "$work/architecture.json"
  fi
  head -9 ../shared/coexp/preprocessed/train.csv >"$work/pairs.tsv"
  cat >"$work/train.json" <<JSON
{"model": {"init": "$work/architecture.json",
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
ort_time() {  # → seconds per inference batch
  NODE_PATH=$build/node/node_modules node -e '
const ort = require("onnxruntime-node");
const [model, threads, batch, seq, steps, vocab] = process.argv.slice(1);
(async () => {
  const s = await ort.InferenceSession.create(model,
      {intraOpNumThreads: +threads, interOpNumThreads: 1, executionMode: "sequential"});
  const n = batch * seq;
  const ids = BigInt64Array.from({length: n}, (_, i) => BigInt(1 + (i * 7919) % (vocab - 1)));
  const feeds = {input_ids: new ort.Tensor("int64", ids, [+batch, +seq]),
                 attention_mask: new ort.Tensor("int64", new BigInt64Array(n).fill(1n), [+batch, +seq])};
  await s.run(feeds);  // warm-up
  const t0 = process.hrtime.bigint();
  for (let i = 0; i < steps; ++i) await s.run(feeds);
  console.log(Number(process.hrtime.bigint() - t0) / 1e9 / steps);
})();' "$work/onnx/model.onnx" "$threads" "$batch" "$seq" "$steps" \
    "$(sed -n 's/.*"vocab_size": *\([0-9]*\).*/\1/p' "$work/onnx/config.json")"
}

hf_time() {  # → seconds per inference batch of the Hugging Face reference (PyTorch), or 0
  if [[ ${HF:-1} == 0 || -n ${ARCH:-} ]] || ! /usr/bin/python3 -c 'import torch' 2>/dev/null; then
    echo 0
    return
  fi
  /usr/bin/python3 scripts/hf_reference.py bench --arch deberta-v3-base --batch "$batch" \
    --seq "$seq" --steps "$steps" --mode infer --threads "$threads" 2>/dev/null |
    sed -n 's/.*"infer_batch_s": *\([0-9.e-]*\).*/\1/p'
}

# One line per round: fp32 bf16 int8 ort hf (seconds per batch).
for ((r = 1; r <= rounds; ++r)); do
  echo "$(cohex_time) $(cohex_time --bf16) $(cohex_time --quantize int8) $(ort_time) $(hf_time)"
done >"$work/rounds.txt"
# median COLUMN [RATIO_TO_COLUMN]: the median over rounds of a column, or of its ratio to another.
median() {
  awk -v c="$1" -v d="${2:-0}" '{ print d ? $c / $d : $c }' "$work/rounds.txt" | sort -g |
    awk '{ v[NR] = $1 } END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'
}
echo "${ARCH:-DeBERTa-v3-base-sized}, random weights, batch $batch x $seq tokens, $threads threads," \
  "medians of $rounds interleaved rounds (each over $steps runs after a warm-up);" \
  "$(date -u +%Y-%m-%d), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 |
    sed 's/^ //'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| engine | s / batch | x ONNX Runtime | x cohex fp32 |"
echo "|---|---|---|---|"
printf '| cohex fp32 | %.3f | %.2f | 1.00 |\n' "$(median 1)" "$(median 1 4)"
printf '| cohex bf16 | %.3f | %.2f | %.2f |\n' "$(median 2)" "$(median 2 4)" "$(median 2 1)"
printf '| cohex int8 (--quantize int8) | %.3f | %.2f | %.2f |\n' "$(median 3)" "$(median 3 4)" \
  "$(median 3 1)"
printf '| ONNX Runtime 1.30 fp32 (cohex export) | %.3f | 1.00 | %.2f |\n' "$(median 4)" \
  "$(median 4 1)"
if [[ $(median 5) != 0 ]]; then
  printf '| Hugging Face reference on PyTorch 1.13 fp32 | %.3f | %.2f | %.2f |\n' "$(median 5)" \
    "$(median 5 4)" "$(median 5 1)"
fi
echo
echo "Rounds (fp32 bf16 int8 ort hf, s / batch; hf 0: not run):"
sed 's/^/    /' "$work/rounds.txt"
