#!/usr/bin/env bash
# What is bit-identical and what is not. Trains one tiny run (the same one as
# scripts/chaos_train.sh: the deberta-v3-tiny fixture, 48 training pairs, 18 steps, one thread,
# OPENBLAS_CORETYPE=Haswell) as the baseline, then variants of it, and prints for each whether
# its final weights are byte-identical to the baseline's and, if not, the largest difference of
# any weight and of the training loss at the last logged step. README, "Determinism".
#
#   scripts/determinism.sh            # prints a markdown table
# Environment: COHEX (default build/cohex), COHEX_COEXP_DIR, COHEX_FIXTURES_DIR, WORK.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/tiny_train.sh
tiny_train_setup determinism
# run NAME ENV... -- SET...: one training into $work/NAME.
run() {
  local name=$1
  shift
  local envs=()
  while [[ $1 != -- ]]; do envs+=("$1"); shift; done
  shift
  local sets=()
  for s in "$@"; do sets+=(--set "$s"); done
  rm -rf "${work:?}/$name"
  env "${envs[@]}" "$cohex" -q train --config "$work/train.json" --set "output_dir=$work/$name" \
    "${sets[@]}" > "$work/$name.log" 2>&1
}
# compare NAME DESCRIPTION: one table row against the baseline.
compare() {
  python3 - "$work/baseline" "$work/$1" "$2" <<'EOF'
import array, json, struct, sys

def weights(run):
    raw = open(f"{run}/final/model.safetensors", "rb").read()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8:8 + n])
    body = raw[8 + n:]
    out = {}
    for name, t in header.items():
        if name == "__metadata__":
            continue
        if t["dtype"] != "F32":
            sys.exit(f"determinism: {name} is {t['dtype']}, expected F32")
        a, b = t["data_offsets"]
        out[name] = array.array("f", body[a:b])
    return out

def last_loss(run):
    rows = [json.loads(l) for l in open(f"{run}/train_log.jsonl")]
    return [r for r in rows if "loss" in r and "eval" not in r][-1]["loss"]

base, other, what = sys.argv[1:]
same = open(f"{base}/final/model.safetensors", "rb").read() == \
    open(f"{other}/final/model.safetensors", "rb").read()
if same:
    print(f"| {what} | yes | 0 | 0 |")
else:
    a, b = weights(base), weights(other)
    diff = max(abs(x - y) for k in a for x, y in zip(a[k], b[k]))
    print(f"| {what} | no | {diff:.2e} | {abs(last_loss(base) - last_loss(other)):.2e} |")
EOF
}
hw=OPENBLAS_CORETYPE=Haswell
run baseline "$hw" --
run again "$hw" --
run threads2 "$hw" -- train.threads=2
run blas_default -u OPENBLAS_CORETYPE --
run bf16 "$hw" -- train.bf16=true
run bf16_again "$hw" -- train.bf16=true
echo "| Variant of the baseline (one thread, OPENBLAS_CORETYPE=Haswell, fp32, seed 0) | byte-identical final weights | largest weight difference | last logged loss difference |"
echo "|---|---|---|---|"
compare again "the same command again"
compare threads2 "two threads (train.threads=2)"
compare blas_default "OPENBLAS_CORETYPE unset (OpenBLAS picks kernels for this CPU)"
compare bf16 "bf16 autocast (train.bf16=true)"
python3 - "$work" <<'EOF'
import sys
w = sys.argv[1]
same = open(f"{w}/bf16/final/model.safetensors", "rb").read() == \
    open(f"{w}/bf16_again/final/model.safetensors", "rb").read()
print(f"| bf16, run twice (against each other) | {'yes' if same else 'no'} | {'0' if same else '-'} | {'0' if same else '-'} |")
EOF
echo
echo "(work folder: $work; $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%F))"
