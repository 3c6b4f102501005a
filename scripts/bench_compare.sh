#!/usr/bin/env bash
# The training-speed comparison with the authors' stack, on this machine, now: the Hugging Face
# reference step
# (scripts/hf_reference.py, Transformers 4.27 restated in PyTorch and checked against its golden
# fixture first) and `cohex bench` at the same shapes and threads, fp32 and bf16; prints both
# JSON lines and the ratios.
#
#   scripts/bench_compare.sh [--arch deberta-v3-base] [--batch 8] [--seq 128] [--steps 3]
#
# Needs Debian's python3-torch (`apt-get install python3-torch`: the LibTorch cohex links) and a
# built build/cohex. Takes about 4 minutes for DeBERTa-v3-base on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
arch=deberta-v3-base batch=8 seq=128 steps=3
while (($#)); do
  case $1 in
    --arch) arch=$2; shift 2 ;;
    --batch) batch=$2; shift 2 ;;
    --seq) seq=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_compare: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
cohex=${COHEX:-build/cohex}
python=/usr/bin/python3  # Debian's interpreter, where python3-torch lives
if ! "$python" -c 'import torch' 2>/dev/null; then
  echo "bench_compare: $python cannot import torch; install Debian's python3-torch" >&2
  exit 2
fi
[[ -x $cohex ]] || { echo "bench_compare: $cohex not found; run scripts/bootstrap.sh" >&2; exit 2; }
threads=$(nproc)
golden=${COHEX_FIXTURES:-../shared/fixtures}/hf-tiny/deberta-v3-tiny.golden.json
if [[ -f $golden ]]; then
  echo "== the reference against Transformers 4.27's golden numbers" >&2
  "$python" scripts/hf_reference.py check "$golden" --cohex "$cohex" >&2
fi
shape=(--arch "$arch" --batch "$batch" --seq "$seq" --steps "$steps")
echo "== reference (PyTorch, $threads threads)" >&2
ref=$("$python" scripts/hf_reference.py bench "${shape[@]}" --threads "$threads")
echo "== cohex fp32" >&2
fp32=$("$cohex" --threads "$threads" bench "${shape[@]}" --mode both --json)
echo "== cohex bf16" >&2
bf16=$("$cohex" --threads "$threads" bench "${shape[@]}" --mode both --json --bf16)
printf '%s\n%s\n%s\n' "$ref" "$fp32" "$bf16"
"$python" - "$ref" "$fp32" "$bf16" <<'PY'
import json, sys
ref, fp32, bf16 = (json.loads(a) for a in sys.argv[1:])
print(f"\n{'':28}{'reference':>12}{'cohex fp32':>12}{'ratio':>8}{'cohex bf16':>12}{'ratio':>8}")
for key, label in (("train_step_s", "training step (s)"), ("infer_batch_s", "inference batch (s)"),
                   ("peak_rss_mb", "peak resident memory (MB)")):
    r, a, b = ref[key], fp32[key], bf16[key]
    print(f"{label:28}{r:12.3f}{a:12.3f}{a / r:8.2f}{b:12.3f}{b / r:8.2f}")
PY
